// Full-reference image quality: MSE, PSNR, SSIM (Wang et al. 2004) and QILV (Aja-Fernandez et al. 2006).
#pragma once
#include <cstdint>
#include <vector>

#include "nodes/types/image.h"

namespace mf::nodes::eval {

struct Similarity {
  double mse = 0.0;
  double psnr = 0.0;  ///< dB, 10 log10(peak^2 / mse); capped at kPsnrCap for identical images
  double ssim = 0.0;
  double qilv = 0.0;
  std::int64_t voxels = 0;
};

inline constexpr double kPsnrCap = 999.0;

/// Compares `image` with `reference` (same grid) over the voxels where mask != 0 (all when mask is null).
/// SSIM and QILV use a Gaussian window of sd `window_sigma_vox` voxels along each axis with more than one
/// voxel (11^d taps at the default 1.5), C1 = (0.01 peak)^2, C2 = (0.03 peak)^2; QILV is the product of
/// the mean, contrast and correlation terms of the local-variance maps (Aja-Fernandez's qilv.m).
Similarity image_similarity(const Image& image, const Image& reference, const std::vector<std::uint8_t>* mask,
                            double peak, double window_sigma_vox = 1.5);

}  // namespace mf::nodes::eval
