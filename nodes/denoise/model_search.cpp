#include "nodes/denoise/model_search.h"

#include <algorithm>
#include <cmath>

#include "nodes/denoise/rician.h"
#include "nodes/denoise/sure.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

double mse(const Image& a, const Image& b) {
  const double s =
      image::ordered_sum(static_cast<std::int64_t>(a.data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
        double acc = 0;
        for (std::int64_t v = lo; v < hi; ++v) {
          const double d = static_cast<double>(a.data[v]) - b.data[v];
          acc += d * d;
        }
        return acc;
      });
  return s / static_cast<double>(std::max<std::size_t>(a.data.size(), 1));
}

ModelSearch::ModelSearch(Image noisy, Image truth, const OptimiseParametersParams& p, const Context& ctx)
    : lower{std::log(p.lambda0_per_sigma[0]), p.sigma0_range_mm[0]},
      upper{std::log(p.lambda0_per_sigma[1]), p.sigma0_range_mm[1]},
      noisy_(std::move(noisy)),
      truth_(std::move(truth)),
      p_(p),
      ctx_(ctx) {
  mse_start_ = mse(bias_correct(noisy_, p.noise_sigma), truth_);
}

DiffusionSchedule ModelSearch::schedule_at(const std::vector<double>& x) const {
  DiffusionSchedule s = p_;
  s.lambda0 = p_.noise_sigma * std::exp(x[0]);
  s.sigma0_mm = x[1];
  return s;
}

double ModelSearch::cost(const std::vector<double>& x, bool with_median) const {
  return mse(diffusion_chain(noisy_, schedule_at(x), p_.noise_sigma, with_median, null_context()), truth_);
}

NelderMeadResult ModelSearch::optimise(bool with_median, double progress_from, double progress_to) {
  const int g = p_.grid_points;
  std::vector<std::vector<double>> points;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const double fi = g == 1 ? 0.5 : double(i) / (g - 1), fj = g == 1 ? 0.5 : double(j) / (g - 1);
      points.push_back({lower[0] + fi * (upper[0] - lower[0]), lower[1] + fj * (upper[1] - lower[1])});
    }
  std::vector<double> values(points.size());
  parallel_for(0, static_cast<std::int64_t>(points.size()), 1, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t i = lo; i < hi; ++i) values[i] = cost(points[i], with_median);
  });
  const double mid = 0.5 * (progress_from + progress_to);
  ctx_.progress(mid);
  ctx_.check_cancelled();
  const auto best = static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin());
  evaluations_ += static_cast<int>(points.size());
  int local = 0;
  auto counted = [&](const std::vector<double>& x) {
    ctx_.check_cancelled();
    ++evaluations_;
    ctx_.progress(mid + (progress_to - mid) * std::min(1.0, double(local++) / std::max(p_.max_evaluations, 1)));
    return cost(x, with_median);
  };
  NelderMeadResult nm{points[best], values[best], 0, true};
  const std::vector<double> step{(upper[0] - lower[0]) / std::max(g - 1, 1), (upper[1] - lower[1]) / std::max(g - 1, 1)};
  if (p_.max_evaluations > 0)
    nm = nelder_mead(counted, points[best], step, lower, upper, p_.max_evaluations, 1e-4 * values[best], 1e-2);
  if (nm.f > values[best]) nm.x = points[best], nm.f = values[best];
  return nm;
}

}  // namespace mf::nodes::denoise
