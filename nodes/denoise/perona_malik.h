// denoise.perona_malik: the classical anisotropic diffusion with the ADPM and ADBL parameter rules (thesis 3.4.1.2).
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct PeronaMalikIn { std::shared_ptr<const Image> image; };
struct PeronaMalikOut { std::shared_ptr<const Image> denoised; };
struct PeronaMalikParams {
  std::string rule = "adpm";         ///< adpm | adbl | fixed
  std::string function = "exp";      ///< exp (eq. 3.3) | rational (eq. 3.4)
  double lambda = 10.0;              ///< intensity/mm, for rule = fixed
  double gradient_quantile = 0.9;    ///< ADPM: lambda at this point of the gradient-magnitude histogram
  double noise_sigma = 0.0;          ///< ADBL: lambda = lambda_per_sigma * noise_sigma
  double lambda_per_sigma = 2.0;
  double time_mm2 = 5.0;             ///< diffusion time
  double dt_mm2 = 0.0;               ///< time step; 0 = the explicit scheme's stable limit
};

PeronaMalikOut perona_malik_run(const PeronaMalikIn& in, const PeronaMalikParams& p, const Context& ctx);
NodeType perona_malik_node();

/// The ADPM threshold: the `q` quantile of |grad I| (central differences, intensity/mm).
double gradient_quantile(const Image& img, double q);

}  // namespace mf::nodes::denoise
