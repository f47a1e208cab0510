#include "nodes/denoise/lmmse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::box_mean;
using image::histogram_mode;

namespace {

std::vector<float> squares(const std::vector<float>& v) {
  std::vector<float> s(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) s[i] = v[i] * v[i];
  return s;
}

}  // namespace

double lmmse_noise_estimate(const Image& img, int radius_vox) {
  return std::sqrt(histogram_mode(box_mean(squares(img.data), img.grid.dims, radius_vox)) / 2);
}

LmmseOut lmmse_run(const LmmseIn& in, const LmmseParams& p, const Context& ctx) {
  const Image& img = *in.image;
  const auto& d = img.grid.dims;
  const std::vector<float> m2 = squares(img.data);
  const std::vector<float> mean2 = box_mean(m2, d, p.radius_vox);
  const std::vector<float> mean4 = box_mean(squares(m2), d, p.radius_vox);
  const double sigma = p.noise_sigma > 0 ? p.noise_sigma : lmmse_noise_estimate(img, p.radius_vox);
  char line[80];
  std::snprintf(line, sizeof line, "lmmse: noise sigma %.4g%s", sigma, p.noise_sigma > 0 ? "" : " (estimated)");
  ctx.log(line);
  const float s2 = static_cast<float>(sigma * sigma);
  auto out = std::make_shared<Image>(img.grid);
  parallel_for(0, static_cast<std::int64_t>(m2.size()), 1 << 14, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      const float e2 = mean2[v], var2 = mean4[v] - e2 * e2;
      // K = 1 - 4 sigma^2 (<M^2> - sigma^2) / (<M^4> - <M^2>^2), clamped to [0, 1] (Aja-Fernandez 2008, eq. 18).
      const float k = var2 > 0 ? std::clamp(1.0f - 4.0f * s2 * (e2 - s2) / var2, 0.0f, 1.0f) : 0.0f;
      const float a2 = e2 - 2.0f * s2 + k * (m2[v] - e2);
      out->data[v] = std::sqrt(std::max(a2, 0.0f));
    }
  });
  return {out};
}

NodeType lmmse_node() {
  return NodeSpec<LmmseIn, LmmseOut, LmmseParams>("denoise.lmmse", 2)
      .doc("LMMSE estimate of the Rician signal (Aja-Fernandez et al. 2008): A^2 = <M^2> - 2 sigma^2 + K (M^2 - <M^2>) "
           "with K = 1 - 4 sigma^2 (<M^2> - sigma^2) / (<M^4> - <M^2>^2) over (2r+1)^d windows (5x5 in the "
           "thesis). Unbiased by construction. noise_sigma = 0 estimates sigma from the mode of <M^2>.")
      .input("image", &LmmseIn::image, "noisy magnitude image")
      .output("denoised", &LmmseOut::denoised, "estimated signal amplitude")
      .param("radius_vox", &LmmseParams::radius_vox, "vox", in_range(1, 10), "window radius (2 = 5x5)")
      .param("noise_sigma", &LmmseParams::noise_sigma, "intensity", at_least(0.0), "noise sd; 0 = estimate")
      .run(&lmmse_run);
}

}  // namespace mf::nodes::denoise
