// Pointwise mutual information: the data term of an FFD level registering across modalities through the
// level's global joint histogram instead of a histogram per control-point window.
#pragma once
#include <vector>

#include "nodes/types/image.h"

namespace mf::nodes::registration {

/// cost(f, m) = -log(p(f, m) / (p(f) p(m))), the joint and marginal distributions of fixed and moving
/// intensities over the working grid (inside the mask when given) under the current transform: 64 x 64
/// bins over each image's range, Gaussian-smoothed by 2.5 bins (Parzen), bilinear between bin centres. Its
/// mean over all voxels is -MI, so a control point's window mean is that window's share of the global
/// -MI: every window is scored by the whole image's statistics (a 16-bin histogram of a cell's few hundred
/// voxels is mostly empty bins; realreg case A: its finer levels barely move the metric).
class PmiTable {
 public:
  PmiTable(const Image& fixed, const Image& moving, const Image* mask, int bins = 64);
  float operator()(float f, float m) const {
    const float a = clamp_bin((f - fixed_lo_) * fixed_scale_), b = clamp_bin((m - moving_lo_) * moving_scale_);
    const int a0 = static_cast<int>(a), b0 = static_cast<int>(b);
    const int a1 = a0 + 1 < bins_ ? a0 + 1 : a0, b1 = b0 + 1 < bins_ ? b0 + 1 : b0;
    const float fa = a - static_cast<float>(a0), fb = b - static_cast<float>(b0);
    const float* r0 = &cost_[static_cast<std::size_t>(a0) * bins_];
    const float* r1 = &cost_[static_cast<std::size_t>(a1) * bins_];
    const float c0 = r0[b0] + fb * (r0[b1] - r0[b0]), c1 = r1[b0] + fb * (r1[b1] - r1[b0]);
    return c0 + fa * (c1 - c0);
  }

 private:
  float clamp_bin(float t) const { return t < 0 ? 0 : t > static_cast<float>(bins_ - 1) ? static_cast<float>(bins_ - 1) : t; }
  int bins_;
  float fixed_lo_, fixed_scale_, moving_lo_, moving_scale_;  ///< intensity -> continuous bin (centres at integers)
  std::vector<float> cost_;                                  ///< bins x bins, fixed bin major
};

}  // namespace mf::nodes::registration
