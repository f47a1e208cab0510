#include "nodes/register/lbfgs.h"

#include <cmath>
#include <deque>

namespace mf::nodes::registration {

namespace {

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

int lbfgs_minimise(const CostFunction& f, std::vector<double>& x, const LbfgsOptions& o,
                   const std::function<void()>& before_iteration) {
  const std::size_t n = x.size();
  std::vector<double> g(n), g_new(n), d(n), x_new(n);
  double fx = f(x, g);
  std::deque<std::vector<double>> s_hist, y_hist;
  std::deque<double> rho_hist;
  std::deque<double> recent{fx};
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    if (before_iteration) before_iteration();
    // Two-loop recursion: d = -H g.
    d = g;
    std::vector<double> alpha(s_hist.size());
    for (std::size_t k = s_hist.size(); k-- > 0;) {
      alpha[k] = rho_hist[k] * dot(s_hist[k], d);
      for (std::size_t i = 0; i < n; ++i) d[i] -= alpha[k] * y_hist[k][i];
    }
    double scale = 0;
    if (!s_hist.empty()) {
      scale = dot(s_hist.back(), y_hist.back()) / dot(y_hist.back(), y_hist.back());
    } else {
      const double gn = std::sqrt(dot(g, g));
      if (gn == 0) break;
      scale = o.first_step / gn;
    }
    for (auto& v : d) v *= scale;
    for (std::size_t k = 0; k < s_hist.size(); ++k) {
      const double beta = rho_hist[k] * dot(y_hist[k], d);
      for (std::size_t i = 0; i < n; ++i) d[i] += s_hist[k][i] * (alpha[k] - beta);
    }
    for (auto& v : d) v = -v;
    double slope = dot(g, d);
    if (slope >= 0) {  // not a descent direction: restart from steepest descent
      s_hist.clear(), y_hist.clear(), rho_hist.clear();
      const double gn = std::sqrt(dot(g, g));
      if (gn == 0) break;
      for (std::size_t i = 0; i < n; ++i) d[i] = -g[i] * o.first_step / gn;
      slope = dot(g, d);
    }
    // Armijo backtracking.
    double t = 1, f_new = fx;
    bool accepted = false;
    for (int ls = 0; ls < 20; ++ls, t *= 0.5) {
      for (std::size_t i = 0; i < n; ++i) x_new[i] = x[i] + t * d[i];
      f_new = f(x_new, g_new);
      if (f_new <= fx + 1e-4 * t * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    std::vector<double> s(n), y(n);
    for (std::size_t i = 0; i < n; ++i) s[i] = x_new[i] - x[i], y[i] = g_new[i] - g[i];
    const double moved = std::sqrt(dot(s, s));
    const double sy = dot(s, y);
    if (sy > 1e-12 * std::sqrt(dot(y, y)) * moved) {
      s_hist.push_back(s), y_hist.push_back(y), rho_hist.push_back(1 / sy);
      if (static_cast<int>(s_hist.size()) > o.memory) s_hist.pop_front(), y_hist.pop_front(), rho_hist.pop_front();
    }
    x = x_new, g = g_new, fx = f_new;
    recent.push_back(fx);
    if (recent.size() > 6) recent.pop_front();
    if (moved < o.min_step) {
      ++it;
      break;
    }
    if (recent.size() == 6 && recent.front() - fx <= o.tolerance * (std::abs(fx) + 1e-12)) {
      ++it;
      break;
    }
  }
  return it;
}

}  // namespace mf::nodes::registration
