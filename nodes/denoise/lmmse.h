// denoise.lmmse: the linear minimum mean square error estimator of the Rician signal (Aja-Fernandez et al. 2008).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct LmmseIn { std::shared_ptr<const Image> image; };
struct LmmseOut { std::shared_ptr<const Image> denoised; };
struct LmmseParams {
  int radius_vox = 2;        ///< window 5x5 (2D) / 5x5x5 (3D)
  double noise_sigma = 0.0;  ///< 0 = estimate as sqrt(mode(<M^2>) / 2) (Aja-Fernandez et al. 2008)
};

LmmseOut lmmse_run(const LmmseIn& in, const LmmseParams& p, const Context& ctx);
NodeType lmmse_node();

/// sigma = sqrt(mode of the local mean of M^2 / 2), the mode taken on a two-level linear histogram: the
/// background-dominated estimator of Aja-Fernandez et al. 2008.
double lmmse_noise_estimate(const Image& img, int radius_vox);

}  // namespace mf::nodes::denoise
