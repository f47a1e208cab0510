// denoise.anisotropic_diffusion: Catte-regularised Weickert diffusion with decaying lambda and sigma (thesis 3.2).
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct AnisotropicDiffusionIn { std::shared_ptr<const Image> image; };
struct AnisotropicDiffusionOut { std::shared_ptr<const Image> denoised; };
struct AnisotropicDiffusionParams {
  double lambda0 = 10.0;    ///< intensity/mm
  double sigma0_mm = 1.0;
  double alpha = 10.0;      ///< mm^2
  double beta = 0.0;        ///< mm^2; 0 = sigma stays sigma0 (thesis: 10)
  int m = 1;                ///< Weickert exponent (g ~ exp(-C_m (lambda/s)^(2m))); thesis: 4
  std::string scheme = "aos";  ///< aos | explicit
  double dt = 0.0;          ///< mm^2, 0 = the scheme's default
  double max_time = 30.0;   ///< mm^2
  int max_iterations = 2000;
  double tolerance = 1e-4;
};

AnisotropicDiffusionOut anisotropic_diffusion_run(const AnisotropicDiffusionIn& in, const AnisotropicDiffusionParams& p,
                                                  const Context& ctx);
NodeType anisotropic_diffusion_node();

}  // namespace mf::nodes::denoise
