// denoise.anisotropic_diffusion: Catte-regularised Weickert diffusion with decaying lambda and sigma (thesis 3.2).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/denoise/diffusion.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct AnisotropicDiffusionIn { std::shared_ptr<const Image> image; };
struct AnisotropicDiffusionOut { std::shared_ptr<const Image> denoised; };
/// The node's params are the schedule itself (all of it but the diffusivity, which stays Weickert's).
using AnisotropicDiffusionParams = DiffusionSchedule;

AnisotropicDiffusionOut anisotropic_diffusion_run(const AnisotropicDiffusionIn& in, const AnisotropicDiffusionParams& p,
                                                  const Context& ctx);
NodeType anisotropic_diffusion_node();

}  // namespace mf::nodes::denoise
