#include "nodes/denoise/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "nodes/denoise/format.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::box_count;
using image::box_mean;
using image::box_sum;
using image::histogram_mode;
using image::ordered_sums;

namespace {

// Rayleigh (Rician with zero signal) has sd/mean = sqrt(4/pi - 1) = 0.523; tissue classes are far below.
constexpr double kMinBackgroundCv = 0.3;
constexpr double kMaxZeroFraction = 0.5;
constexpr std::int64_t kMinBackgroundVoxels = 50;
constexpr float kMajority = 0.8f;

}  // namespace

double tissue_noise_estimate(const Image& img) {
  const auto& d = img.grid.dims;
  std::vector<float> sq(img.data.size()), nonzero(img.data.size());
  for (std::size_t v = 0; v < sq.size(); ++v) {
    sq[v] = img.data[v] * img.data[v];
    nonzero[v] = img.data[v] != 0.0f ? 1.0f : 0.0f;
  }
  const std::vector<float> s1 = box_sum(img.data, d, 1), s2 = box_sum(sq, d, 1), nz = box_sum(nonzero, d, 1);
  const std::vector<float> count = box_count(d, 1);
  std::vector<float> var;
  var.reserve(img.data.size() / 2);
  double full = 0;
  for (int a = 0; a < 3; ++a) full = a == 0 ? (d[a] > 1 ? 3 : 1) : full * (d[a] > 1 ? 3 : 1);
  for (std::size_t v = 0; v < sq.size(); ++v) {
    if (count[v] != full || nz[v] != full) continue;  // inside the object, away from the border
    const double n = count[v], mean = s1[v] / n;
    var.push_back(static_cast<float>(std::max(0.0, (s2[v] - n * mean * mean) / (n - 1))));
  }
  if (var.size() < 100) return 0.0;
  const double k = full - 1;
  return std::sqrt(histogram_mode(var) * k / (k - 2));
}

namespace {

// Sums of the image over its background voxels.
struct Background {
  std::string where;  ///< "the background mask", "background class 0" or "background classes 0..1"
  double n = 0, sum = 0, sum2 = 0, zeros = 0;
};

// A template, not a std::function: the predicate runs once per voxel.
template <class InBackground>
Background sum_over(const Image& img, InBackground in_background) {
  enum { kN, kSum, kSum2, kZeros, kWidth };
  const auto s = ordered_sums(static_cast<std::int64_t>(img.data.size()), 1 << 16, kWidth,
                              [&](std::int64_t lo, std::int64_t hi, double* o) {
                                for (std::int64_t v = lo; v < hi; ++v) {
                                  if (!in_background(v)) continue;
                                  const double x = img.data[v];
                                  o[kN] += 1;
                                  o[kSum] += x;
                                  o[kSum2] += x * x;
                                  o[kZeros] += x == 0.0 ? 1 : 0;
                                }
                              });
  return {"", s[kN], s[kSum], s[kSum2], s[kZeros]};
}

// With labels the background is classes background_class..top, a voxel counting when at least kMajority of
// its window is background (so that bright noise voxels inside the air count, with no truncation of the
// Rayleigh tail, and dark tissue at the head's edge does not). It starts as the one class; when FCM has
// split the air between two close classes (icbm152 at sigma 25: centres 30.2 and 31.8, interleaved voxel
// by voxel), no window is mostly the first, so the next class joins until the background is big enough.
Background labelled_background(const Image& img, const Image& labels, const NoiseEstimateParams& p, const Context& ctx) {
  const float cls = static_cast<float>(p.background_class);
  float top = cls, max_label = cls;
  for (float l : labels.data) max_label = std::max(max_label, l);
  auto select = [&] {
    auto is_background_label = [&](float l) { return l >= cls && l <= top; };
    if (p.background_radius_vox <= 0)
      return sum_over(img, [&](std::int64_t v) { return is_background_label(labels.data[v]); });
    std::vector<float> is_bg(labels.data.size());
    for (std::size_t v = 0; v < is_bg.size(); ++v) is_bg[v] = is_background_label(labels.data[v]) ? 1.0f : 0.0f;
    const std::vector<float> majority = box_mean(is_bg, img.grid.dims, p.background_radius_vox);
    return sum_over(img, [&](std::int64_t v) { return majority[v] >= kMajority; });
  };
  Background b = select();
  while (b.n < kMinBackgroundVoxels && top < max_label) {
    top += 1;
    b = select();
  }
  const std::string classes = top > cls ? "classes " + std::to_string(p.background_class) + ".." +
                                              std::to_string(static_cast<int>(top))
                                        : "class " + std::to_string(p.background_class);
  if (top > cls)
    ctx.log("background class " + std::to_string(p.background_class) + " alone is too small; FCM split the air, so " +
            "the background is " + classes);
  b.where = "background " + classes;
  return b;
}

// A zero-filled background (masked, skull-stripped or clipped images) holds no noise: estimate from the
// tissue when asked to (zero_background: tissue), else refuse.
NoiseEstimateOut zero_filled_background(const Image& img, const Background& b, const NoiseEstimateParams& p,
                                        const Context& ctx) {
  const double zeros = b.zeros / b.n;
  if (p.zero_background != "tissue")
    throw Error(b.where + " is zero-filled (" + fmt(100 * zeros) + "% of its voxels are exactly 0), as in a masked or "
                "skull-stripped image, so its noise cannot be measured there",
                "give the noise level with sigma, a mask of background that was not zeroed, or zero_background: tissue");
  const double sigma = tissue_noise_estimate(img);
  if (!(sigma > 0))
    throw Error(b.where + " is zero-filled and the object has too little texture to measure the noise",
                "give the noise level with sigma");
  ctx.log("the background is zero-filled (" + fmt(100 * zeros) + "% zeros): noise sigma " + fmt(sigma) +
          " from the mode of the local variance inside the object");
  auto out = std::make_shared<Scalars>();
  out->set("sigma", sigma, "intensity").set("background_voxels", 0).set("zero_filled", 1);
  return {out};
}

// The FCM class boundary truncates the Rayleigh tail of the air at high noise (-10% to -15% at sigma 25 on
// colin27): re-select the background spatially, as the voxels where the image smoothed by a 2-voxel
// Gaussian is below refine_threshold * sigma, and re-apply the estimator there, refine_iterations times.
double refine_in_air(const Image& img, double sigma, const NoiseEstimateParams& p, std::int64_t& count,
                     const Context& ctx) {
  const auto& sp = img.grid.spacing;
  const Image smooth = gaussian_blur(img, {2 * sp[0], 2 * sp[1], 2 * sp[2]});
  for (int it = 0; it < p.refine_iterations; ++it) {
    const float limit = static_cast<float>(p.refine_threshold * sigma);
    const auto r = ordered_sums(static_cast<std::int64_t>(img.data.size()), 1 << 16, 2,
                                [&](std::int64_t lo, std::int64_t hi, double* o) {
                                  for (std::int64_t v = lo; v < hi; ++v)
                                    if (smooth.data[v] < limit) o[0] += 1, o[1] += double(img.data[v]) * img.data[v];
                                });
    if (r[0] < kMinBackgroundVoxels) break;
    sigma = std::sqrt(r[1] / r[0] / 2);
    count = static_cast<std::int64_t>(r[0]);
  }
  ctx.log("refined noise sigma " + fmt(sigma) + " from " + std::to_string(count) +
          " voxels where the smoothed image is below " + fmt(p.refine_threshold) + " sigma");
  return sigma;
}

}  // namespace

NoiseEstimateOut noise_estimate_run(const NoiseEstimateIn& in, const NoiseEstimateParams& p, const Context& ctx) {
  auto out = std::make_shared<Scalars>();
  if (p.sigma > 0) {
    out->set("sigma", p.sigma, "intensity").set("background_voxels", 0);
    return {out};
  }
  const Image& img = *in.image;
  const Image* sel = in.mask ? in.mask.get() : in.labels.get();
  if (!sel)
    throw Error("no background to estimate the noise from",
                "connect labels (e.g. fcm.labels) or a background mask, or give the noise level with sigma");
  require_same_grid(sel->grid, img.grid, in.mask ? "input 'mask'" : "input 'labels'", "input 'image'");
  Background b;
  if (in.mask) {
    b = sum_over(img, [&](std::int64_t v) { return sel->data[v] > 0.5f; });
    b.where = "the background mask";
  } else {
    b = labelled_background(img, *sel, p, ctx);
  }
  auto count = static_cast<std::int64_t>(b.n);
  if (count < kMinBackgroundVoxels)
    throw Error(b.where + " has " + std::to_string(count) + " voxels, too few to estimate the noise",
                "the image may have no background (air): pass a background mask or an explicit sigma");
  if (b.zeros / count > kMaxZeroFraction) return zero_filled_background(img, b, p, ctx);
  const double mean = b.sum / count, mean2 = b.sum2 / count;
  const double cv = mean > 0 ? std::sqrt(std::max(0.0, mean2 - mean * mean)) / mean : 0.0;
  if (cv < kMinBackgroundCv)
    throw Error(b.where + " (mean " + fmt(mean) + ") does not look like noise on a zero signal: its sd/mean is " + fmt(cv) +
                    ", Rayleigh background noise gives 0.52",
                "the image may have no background (air): pass a background mask or an explicit sigma");
  double sigma = std::sqrt(mean2 / 2);  // thesis eq. 3.12
  ctx.log("noise sigma " + fmt(sigma) + " from " + std::to_string(count) + " voxels of " + b.where);
  if (!in.mask && p.refine_iterations > 0) sigma = refine_in_air(img, sigma, p, count, ctx);
  out->set("sigma", sigma, "intensity")
      .set("background_voxels", static_cast<double>(count))
      .set("background_mean", mean, "intensity")
      .set("background_cv", cv)
      .set("zero_filled", 0);
  return {out};
}

NodeType noise_estimate_node() {
  return NodeSpec<NoiseEstimateIn, NoiseEstimateOut, NoiseEstimateParams>("denoise.noise_estimate", 1)
      .doc("Rician noise sd from the background, sigma = sqrt(E(I_b^2) / 2) (Nowak 1999; thesis eq. 3.12), the "
           "background being a mask or the air of FCM labels; sigma > 0 bypasses the estimate. How the background "
           "is chosen, and which backgrounds it refuses, is in docs/denoising.md.")
      .input("image", &NoiseEstimateIn::image, "noisy magnitude image")
      .optional_input("labels", &NoiseEstimateIn::labels, "class labels, e.g. from denoise.fcm_classify")
      .optional_input("mask", &NoiseEstimateIn::mask, "background mask (> 0.5); takes precedence over labels")
      .output("noise", &NoiseEstimateOut::noise,
              "sigma (intensity), background_voxels, background_mean, background_cv (or zero_filled = 1)")
      .param("sigma", &NoiseEstimateParams::sigma, "intensity", at_least(0.0), "known noise sd; 0 = estimate")
      .param("background_class", &NoiseEstimateParams::background_class, "", in_range(0, 31), "label of the background")
      .param("background_radius_vox", &NoiseEstimateParams::background_radius_vox, "vox", in_range(0, 10),
             "background = voxels whose window is >= 80% background class; 0 = the class itself")
      .param("refine_iterations", &NoiseEstimateParams::refine_iterations, "", in_range(0, 100),
             "re-estimates on the voxels whose 2-voxel-smoothed value is below refine_threshold * sigma; 0 = off")
      .param("refine_threshold", &NoiseEstimateParams::refine_threshold, "", in_range(1.0, 10.0),
             "in units of sigma; air averages 1.25 sigma")
      .choice("zero_background", &NoiseEstimateParams::zero_background, {"error", "tissue"},
              "zero-filled background: refuse, or estimate from the local variance inside the object")
      .run(&noise_estimate_run);
}

}  // namespace mf::nodes::denoise
