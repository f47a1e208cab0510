#include "nodes/denoise/nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mf::nodes::denoise {

NelderMeadResult nelder_mead(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                             const std::vector<double>& step, const std::vector<double>& lower,
                             const std::vector<double>& upper, int max_evaluations, double f_tolerance,
                             double x_tolerance) {
  const std::size_t n = x0.size();
  NelderMeadResult r;
  auto clamp = [&](std::vector<double> x) {
    for (std::size_t a = 0; a < n; ++a) x[a] = std::clamp(x[a], lower[a], upper[a]);
    return x;
  };
  auto eval = [&](const std::vector<double>& x) {
    ++r.evaluations;
    return f(x);
  };
  std::vector<std::vector<double>> p(n + 1, clamp(x0));
  std::vector<double> fv(n + 1);
  for (std::size_t a = 0; a < n; ++a) {
    p[a + 1][a] += step[a];
    if (p[a + 1][a] > upper[a]) p[a + 1][a] = p[0][a] - step[a];  // step inwards at an upper bound
    p[a + 1] = clamp(p[a + 1]);
  }
  for (std::size_t v = 0; v <= n; ++v) fv[v] = eval(p[v]);
  std::vector<std::size_t> order(n + 1);
  while (r.evaluations < max_evaluations) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fv[a] < fv[b]; });
    const std::size_t best = order[0], worst = order[n], second = order[n - 1];
    double spread_x = 0;
    for (std::size_t v = 0; v <= n; ++v)
      for (std::size_t a = 0; a < n; ++a) spread_x = std::max(spread_x, std::abs(p[v][a] - p[best][a]));
    if (fv[worst] - fv[best] <= f_tolerance && spread_x <= x_tolerance) {
      r.converged = true;
      break;
    }
    std::vector<double> centroid(n, 0.0);
    for (std::size_t v = 0; v <= n; ++v)
      if (v != worst)
        for (std::size_t a = 0; a < n; ++a) centroid[a] += p[v][a] / static_cast<double>(n);
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t a = 0; a < n; ++a) x[a] = centroid[a] + t * (p[worst][a] - centroid[a]);
      return clamp(x);
    };
    const auto xr = along(-1.0);
    const double fr = eval(xr);
    if (fr < fv[best]) {
      const auto xe = along(-2.0);
      const double fe = eval(xe);
      if (fe < fr) p[worst] = xe, fv[worst] = fe;
      else p[worst] = xr, fv[worst] = fr;
      continue;
    }
    if (fr < fv[second]) {
      p[worst] = xr, fv[worst] = fr;
      continue;
    }
    const bool outside = fr < fv[worst];
    const auto xc = along(outside ? -0.5 : 0.5);
    const double fc = eval(xc);
    if (fc < (outside ? fr : fv[worst])) {
      p[worst] = xc, fv[worst] = fc;
      continue;
    }
    for (std::size_t v = 0; v <= n; ++v) {
      if (v == best) continue;
      for (std::size_t a = 0; a < n; ++a) p[v][a] = p[best][a] + 0.5 * (p[v][a] - p[best][a]);
      fv[v] = eval(p[v]);
    }
  }
  const auto it = std::min_element(fv.begin(), fv.end());
  r.x = p[static_cast<std::size_t>(it - fv.begin())];
  r.f = *it;
  return r;
}

}  // namespace mf::nodes::denoise
