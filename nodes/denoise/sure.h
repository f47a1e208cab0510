// Monte-Carlo SURE (Ramani, Blu & Unser 2008): the MSE of a denoising chain against the unknown truth,
// estimated from the noisy image alone. The optimiser uses it to decide whether the final median helps and
// to refine (lambda0, sigma0) on the image itself.
#pragma once
#include <cstdint>
#include <vector>

#include "framework/context.h"
#include "nodes/denoise/diffusion.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

/// A fixed random probe of one noisy image: I + epsilon b with b ~ N(0, 1) per voxel (seeded), and the
/// voxels the estimate sums over.
struct SureProbe {
  Image perturbed;
  std::vector<float> direction;    ///< b
  double epsilon = 0;              ///< 0.05 sigma: small against the noise, large against float rounding
  std::vector<std::uint8_t> mask;  ///< sure_mask: the voxels summed over
  std::int64_t mask_voxels = 0;
};

/// bias_correct(diffuse(I, s), sigma), then the 3^d median when `median`: the chain whose output the
/// optimiser scores, on the synthetic model against its truth and on the real image by SURE.
Image diffusion_chain(const Image& in, const DiffusionSchedule& s, double sigma, bool median, const Context& ctx);

/// Where the 1-voxel-smoothed image exceeds 3 sigma: SURE assumes Gaussian noise of sd sigma, and
/// magnitude (Rician) noise is close to it there (the head, not the air).
std::vector<std::uint8_t> sure_mask(const Image& noisy, double sigma);

/// The probe of `noisy` summing over `mask` (sure_mask of the same image).
SureProbe make_sure_probe(const Image& noisy, double sigma, std::vector<std::uint8_t> mask);

/// The share of the object (the voxels of `pseudo_truth` above its lowest class, the background) inside
/// `mask`: the part of the image whose MSE SURE estimates. Same grid as the mask's image.
double sure_coverage(const std::vector<std::uint8_t>& mask, const Image& pseudo_truth);

/// SURE of bias_correct(diffuse(I, s), sigma), followed by the 3^d median when `median`, over the probe's
/// mask: (1/n) sum (D(I) - I)^2 - sigma^2 + (2 sigma^2 / n) b . (D(I + eps b) - D(I)) / eps. Two
/// diffusions of the whole image.
double chain_sure(const Image& noisy, const SureProbe& probe, const DiffusionSchedule& s, double sigma, bool median,
                  const Context& ctx);

struct MedianSure {
  double with_median = 0, without = 0;
};

/// Both of chain_sure's answers for one schedule from one pair of diffusions.
MedianSure chain_sure_with_and_without_median(const Image& noisy, const SureProbe& probe, const DiffusionSchedule& s,
                                              double sigma, const Context& ctx);

}  // namespace mf::nodes::denoise
