// The shared part of the denoising benchmarks: loading the ground truth, the cases, noise and metrics.
#pragma once
#include <string>
#include <vector>

#include "nodes/types/image.h"

namespace mf::bench {

/// One ground-truth image of the protocol: the mid-axial 2D slice or the whole 3D volume.
struct Case {
  std::string name;  ///< "2d" | "3d"
  Image truth;
};

/// Reads an image through the registry (NIfTI, MetaImage or .mfv), or a raw float32 file given as
/// "raw:NX,NY,NZ:path" (x fastest, 1 mm spacing).
Image load_image(const std::string& spec);

/// The thesis protocol's cases from `truth`: "2d" = the axial slice z = nz/2, "3d" = the volume.
std::vector<Case> make_cases(const Image& truth, const std::vector<std::string>& names);

/// The noisy image of (case, sigma): Rician noise with a fixed seed per sigma.
Image noisy_image(const Image& truth, double sigma);

struct Metrics {
  double mse = 0, mse_masked = 0, ssim = 0, qilv = 0;
};
/// MSE, SSIM and QILV over the whole image, and MSE inside reference > 10.
Metrics measure(const Image& image, const Image& reference);

std::vector<double> parse_list(const std::string& text);
std::vector<std::string> split(const std::string& text);

}  // namespace mf::bench
