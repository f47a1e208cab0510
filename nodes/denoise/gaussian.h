// denoise.gaussian: the linear rival, a Gaussian blur with the denoisers' ports.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct GaussianIn { std::shared_ptr<const Image> image; };
struct GaussianOut { std::shared_ptr<const Image> denoised; };
struct GaussianParams { double sigma_mm = 1.0; };

GaussianOut gaussian_run(const GaussianIn& in, const GaussianParams& p, const Context& ctx);
NodeType gaussian_node();

}  // namespace mf::nodes::denoise
