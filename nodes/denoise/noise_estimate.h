// denoise.noise_estimate: Rician noise sd from the background (Nowak 1999; thesis eq. 3.12).
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::denoise {

struct NoiseEstimateIn { std::shared_ptr<const Image> image, labels, mask; };
struct NoiseEstimateOut { std::shared_ptr<const Scalars> noise; };
struct NoiseEstimateParams {
  double sigma = 0.0;        ///< > 0: use this value instead of estimating (for images without background)
  int background_class = 0;  ///< label taken as background when `labels` is connected
  /// With labels: a voxel is background when at least 80% of its (2r+1)^d window has the background label,
  /// so that bright noise voxels inside the air count (no truncation of the Rayleigh tail) and dark tissue
  /// at the head's edge does not; 0 = the class itself.
  int background_radius_vox = 2;
  /// With labels: then re-select the background spatially, as the voxels where the image smoothed by a
  /// 2-voxel Gaussian is below refine_threshold * sigma (air: ~1.25 sigma), and re-apply the estimator there,
  /// this many times. This removes the truncation of the Rayleigh tail that the FCM class boundary causes at
  /// high noise (-10% to -15% at sigma 25 on colin27 without it); 0 = off.
  int refine_iterations = 4;
  double refine_threshold = 1.6;
  /// What to do when the background is zero-filled (masked, skull-stripped or clipped images, such as
  /// every T1 in shared/data): "error", or "tissue" = estimate from the mode of the local variance inside
  /// the object, where high-SNR Rician noise is close to Gaussian (Aja-Fernandez et al. 2008).
  std::string zero_background = "error";
};

/// sigma from the mode of the unbiased 3^d sample variance over voxels whose window holds no zero,
/// corrected for the chi-square mode: sigma^2 = mode * k / (k - 2), k = window size - 1.
double tissue_noise_estimate(const Image& img);

NoiseEstimateOut noise_estimate_run(const NoiseEstimateIn& in, const NoiseEstimateParams& p, const Context& ctx);
NodeType noise_estimate_node();

}  // namespace mf::nodes::denoise
