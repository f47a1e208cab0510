#include "nodes/register/pmi.h"

#include <algorithm>
#include <cmath>

namespace mf::nodes::registration {

namespace {

// The Parzen window of the histogram: a Gaussian of 2.5 bins along both axes, truncated at 3 sigma. A
// wide window lets an intensity pair near the histogram's ridge cost in proportion to its distance from
// it, not by the few counts of its own bin. Measured on realreg (2026-12-24), case A head ASSD after
// three mi levels from 25 mm (lambda 5): one bin truncated at one bin (before) 0.764 mm, one bin 0.685,
// two 0.636, three 0.644; in graphs/register_multimodal_fine.yaml, case A / case D (identity truth, mean
// |u| in the brain): two bins 0.439 / 0.500 mm, 2.5 bins 0.447 / 0.480.
void smooth(std::vector<double>& h, int bins) {
  constexpr double kSigma = 2.5;
  constexpr int kRadius = 8;  // ceil(3 sigma)
  double k[2 * kRadius + 1], ks = 0;
  for (int o = -kRadius; o <= kRadius; ++o) ks += k[o + kRadius] = std::exp(-0.5 * o * o / (kSigma * kSigma));
  for (double& x : k) x /= ks;
  std::vector<double> t(h.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (int a = 0; a < bins; ++a)
      for (int b = 0; b < bins; ++b) {
        double s = 0;
        for (int o = -kRadius; o <= kRadius; ++o) {
          const int i = pass == 0 ? std::clamp(a + o, 0, bins - 1) : a, j = pass == 0 ? b : std::clamp(b + o, 0, bins - 1);
          s += k[o + kRadius] * h[static_cast<std::size_t>(i) * bins + j];
        }
        t[static_cast<std::size_t>(a) * bins + b] = s;
      }
    h.swap(t);
  }
}

}  // namespace

PmiTable::PmiTable(const Image& fixed, const Image& moving, const Image* mask, int bins) : bins_(bins) {
  const auto [flo, fhi] = std::minmax_element(fixed.data.begin(), fixed.data.end());
  const auto [mlo, mhi] = std::minmax_element(moving.data.begin(), moving.data.end());
  fixed_lo_ = *flo, moving_lo_ = *mlo;
  fixed_scale_ = static_cast<float>(bins - 1) / std::max(1e-6f, *fhi - *flo);
  moving_scale_ = static_cast<float>(bins - 1) / std::max(1e-6f, *mhi - *mlo);
  // Each sample spreads over its 4 nearest bin centres (the lookup's bilinear weights), then the Parzen blur.
  std::vector<double> joint(static_cast<std::size_t>(bins) * bins, 0.0);
  double total = 0;
  for (std::size_t v = 0; v < fixed.data.size(); ++v) {
    if (mask && mask->data[v] <= 0.5f) continue;
    const float a = clamp_bin((fixed.data[v] - fixed_lo_) * fixed_scale_), b = clamp_bin((moving.data[v] - moving_lo_) * moving_scale_);
    const int a0 = static_cast<int>(a), b0 = static_cast<int>(b);
    const int a1 = std::min(a0 + 1, bins - 1), b1 = std::min(b0 + 1, bins - 1);
    const double fa = a - static_cast<float>(a0), fb = b - static_cast<float>(b0);
    joint[static_cast<std::size_t>(a0) * bins + b0] += (1 - fa) * (1 - fb);
    joint[static_cast<std::size_t>(a0) * bins + b1] += (1 - fa) * fb;
    joint[static_cast<std::size_t>(a1) * bins + b0] += fa * (1 - fb);
    joint[static_cast<std::size_t>(a1) * bins + b1] += fa * fb;
    total += 1;
  }
  smooth(joint, bins);
  std::vector<double> pf(bins, 0.0), pm(bins, 0.0);
  for (int a = 0; a < bins; ++a)
    for (int b = 0; b < bins; ++b) {
      const double p = joint[static_cast<std::size_t>(a) * bins + b] / std::max(1.0, total);
      joint[static_cast<std::size_t>(a) * bins + b] = p;
      pf[a] += p, pm[b] += p;
    }
  // A floor of a millionth keeps the cost of an intensity pair never seen finite.
  constexpr double kFloor = 1e-6;
  cost_.resize(joint.size());
  for (int a = 0; a < bins; ++a)
    for (int b = 0; b < bins; ++b) {
      const double p = joint[static_cast<std::size_t>(a) * bins + b];
      cost_[static_cast<std::size_t>(a) * bins + b] = static_cast<float>(-std::log((p + kFloor) / (pf[a] * pm[b] + kFloor)));
    }
}

}  // namespace mf::nodes::registration
