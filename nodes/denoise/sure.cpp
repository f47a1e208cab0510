#include "nodes/denoise/sure.h"

#include <algorithm>

#include "nodes/denoise/rician.h"
#include "nodes/filter/median.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::ordered_sums;

namespace {

constexpr std::uint64_t kProbeSeed = 0x5a4e;  // fixed: the decision must not change between runs

}  // namespace

Image diffusion_chain(const Image& in, const DiffusionSchedule& s, double sigma, bool median, const Context& ctx) {
  Image out = bias_correct(diffuse(in, s, ctx), sigma);
  return median ? filter::median3(out) : out;
}

std::vector<std::uint8_t> sure_mask(const Image& noisy, double sigma) {
  const auto& sp = noisy.grid.spacing;
  const Image smooth = gaussian_blur(noisy, {sp[0], sp[1], sp[2]});
  std::vector<std::uint8_t> mask(noisy.data.size());
  for (std::size_t v = 0; v < mask.size(); ++v) mask[v] = smooth.data[v] > 3 * sigma ? 1 : 0;
  return mask;
}

SureProbe make_sure_probe(const Image& noisy, double sigma, std::vector<std::uint8_t> mask) {
  SureProbe p;
  p.epsilon = 0.05 * sigma;
  p.perturbed = noisy;
  p.direction.resize(noisy.data.size());
  // Each voxel's deviate depends on its index alone, so the probe is the same for any thread count.
  parallel_for(0, static_cast<std::int64_t>(noisy.data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      double z1, z2;
      normal_pair(kProbeSeed, static_cast<std::uint64_t>(v), z1, z2);
      p.direction[v] = static_cast<float>(z1);
      p.perturbed.data[v] += static_cast<float>(p.epsilon * z1);
    }
  });
  p.mask = std::move(mask);
  p.mask_voxels = std::count(p.mask.begin(), p.mask.end(), std::uint8_t{1});
  return p;
}

double sure_coverage(const std::vector<std::uint8_t>& mask, const Image& pseudo_truth) {
  const auto& t = pseudo_truth.data;
  if (t.empty()) return 0.0;
  const float background = *std::min_element(t.begin(), t.end());
  std::int64_t object = 0, seen = 0;
  for (std::size_t v = 0; v < t.size(); ++v)
    if (t[v] > background) ++object, seen += mask[v];
  return object > 0 ? double(seen) / double(object) : 0.0;
}

namespace {

// SURE from the chain's outputs on the image (d) and on its perturbed copy (dp).
double sure_of(const Image& noisy, const SureProbe& probe, const Image& d, const Image& dp, double sigma) {
  enum { kN, kResidual, kDivergence, kWidth };
  const auto sums = ordered_sums(static_cast<std::int64_t>(noisy.data.size()), 1 << 16, kWidth,
                                 [&](std::int64_t lo, std::int64_t hi, double* o) {
                                   for (std::int64_t v = lo; v < hi; ++v) {
                                     if (!probe.mask[v]) continue;
                                     const double r = double(d.data[v]) - noisy.data[v];
                                     o[kN] += 1;
                                     o[kResidual] += r * r;
                                     o[kDivergence] += probe.direction[v] * (double(dp.data[v]) - d.data[v]);
                                   }
                                 });
  if (sums[kN] < 1) return 0.0;
  const double s2 = sigma * sigma;
  return sums[kResidual] / sums[kN] - s2 + 2 * s2 * sums[kDivergence] / (probe.epsilon * sums[kN]);
}

}  // namespace

double chain_sure(const Image& noisy, const SureProbe& probe, const DiffusionSchedule& s, double sigma, bool median,
                  const Context& ctx) {
  return sure_of(noisy, probe, diffusion_chain(noisy, s, sigma, median, ctx),
                 diffusion_chain(probe.perturbed, s, sigma, median, ctx), sigma);
}

MedianSure chain_sure_with_and_without_median(const Image& noisy, const SureProbe& probe, const DiffusionSchedule& s,
                                              double sigma, const Context& ctx) {
  const Image d = diffusion_chain(noisy, s, sigma, false, ctx);
  const Image dp = diffusion_chain(probe.perturbed, s, sigma, false, ctx);
  return {sure_of(noisy, probe, filter::median3(d), filter::median3(dp), sigma), sure_of(noisy, probe, d, dp, sigma)};
}

}  // namespace mf::nodes::denoise
