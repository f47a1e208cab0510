#include "nodes/register/metric.h"

#include <algorithm>
#include <cmath>

#include "framework/error.h"
#include "nodes/types/bspline.h"

namespace mf::nodes::registration {

Metric metric_from_name(const std::string& name) {
  if (name == "sad") return Metric::Sad;
  if (name == "ssd") return Metric::Ssd;
  if (name == "ncc") return Metric::Ncc;
  if (name == "nmi") return Metric::Nmi;
  throw Error("unknown metric '" + name + "'", "use sad, ssd, ncc or nmi");
}

const char* metric_name(Metric m) {
  switch (m) {
    case Metric::Sad: return "sad";
    case Metric::Ssd: return "ssd";
    case Metric::Ncc: return "ncc";
    case Metric::Nmi: return "nmi";
  }
  return "?";
}

namespace {

double ncc_cost(const std::vector<float>& f, const std::vector<float>& m, std::vector<double>* d) {
  const double n = static_cast<double>(f.size());
  double mf = 0, mm = 0;
  for (std::size_t i = 0; i < f.size(); ++i) mf += f[i], mm += m[i];
  mf /= n, mm /= n;
  double sff = 0, smm = 0, sfm = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double a = f[i] - mf, b = m[i] - mm;
    sff += a * a, smm += b * b, sfm += a * b;
  }
  if (sff <= 0 || smm <= 0) {  // a constant image correlates with nothing
    if (d) d->assign(f.size(), 0.0);
    return 0;
  }
  const double denom = std::sqrt(sff * smm);
  if (d) {
    d->resize(f.size());
    // d(sfm/denom)/dm_i = (f_i - mf)/denom - sfm (m_i - mm) / (denom smm); the mean terms cancel.
    for (std::size_t i = 0; i < f.size(); ++i) (*d)[i] = -((f[i] - mf) / denom - sfm * (m[i] - mm) / (denom * smm));
  }
  return -sfm / denom;
}

double nmi_cost(const std::vector<float>& f, const std::vector<float>& m, std::vector<double>* d, const HistogramRange& r) {
  const int nb = r.bins;
  const double fw = (r.fixed_max - r.fixed_min) / nb, mw = (r.moving_max - r.moving_min) / (nb - 3);
  // Moving intensities map to continuous bin positions 1 .. nb-2 so the 4 Parzen taps stay inside.
  auto fixed_bin = [&](float v) { return std::clamp(static_cast<int>((v - r.fixed_min) / fw), 0, nb - 1); };
  auto moving_pos = [&](float v) { return std::clamp((v - r.moving_min) / mw + 1.0, 1.0, nb - 2.0 - 1e-9); };
  std::vector<double> joint(static_cast<std::size_t>(nb * nb), 0.0);
  const double n = static_cast<double>(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const int a = fixed_bin(f[i]);
    const double t = moving_pos(m[i]);
    const int b0 = static_cast<int>(std::floor(t)) - 1;
    const auto w = bspline_weights(t - std::floor(t));
    for (int q = 0; q < 4; ++q) joint[static_cast<std::size_t>(a * nb + b0 + q)] += w[q] / n;
  }
  std::vector<double> pf(nb, 0.0), pm(nb, 0.0);
  for (int a = 0; a < nb; ++a)
    for (int b = 0; b < nb; ++b) pf[a] += joint[a * nb + b], pm[b] += joint[a * nb + b];
  auto plogp = [](double p) { return p > 0 ? p * std::log(p) : 0.0; };
  double hf = 0, hm = 0, hfm = 0;
  for (int a = 0; a < nb; ++a) hf -= plogp(pf[a]), hm -= plogp(pm[a]);
  for (double p : joint) hfm -= plogp(p);
  if (hfm <= 0) {  // both images constant
    if (d) d->assign(f.size(), 0.0);
    return -1;
  }
  const double nmi = (hf + hm) / hfm;
  if (d) {
    // dNMI/dp(a,b) through H(M) and H(F,M) (H(F) does not depend on the moving samples), then
    // dp(a,b)/dm_i through the Parzen window's derivative.
    auto dlog = [](double p) { return p > 0 ? std::log(p) + 1 : 0.0; };
    std::vector<double> g(static_cast<std::size_t>(nb * nb));
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b) {
        const double dhm = -dlog(pm[b]), dhfm = -dlog(joint[a * nb + b]);
        g[a * nb + b] = (dhm * hfm - (hf + hm) * dhfm) / (hfm * hfm);
      }
    d->resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int a = fixed_bin(f[i]);
      const double t = moving_pos(m[i]);
      const bool clamped = t <= 1.0 || t >= nb - 2.0 - 1e-9;
      const int b0 = static_cast<int>(std::floor(t)) - 1;
      const auto dw = bspline_derivative_weights(t - std::floor(t));
      double s = 0;
      for (int q = 0; q < 4; ++q) s += g[a * nb + b0 + q] * dw[q];
      (*d)[i] = clamped ? 0.0 : -s / (n * mw);
    }
  }
  return -nmi;
}

}  // namespace

double metric_cost(Metric metric, const std::vector<float>& f, const std::vector<float>& m, std::vector<double>* d,
                   const HistogramRange& range) {
  const double n = static_cast<double>(f.size());
  switch (metric) {
    case Metric::Sad: {
      double s = 0;
      if (d) d->resize(f.size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        const double e = static_cast<double>(m[i]) - f[i];
        s += std::abs(e);
        if (d) (*d)[i] = (e > 0 ? 1.0 : e < 0 ? -1.0 : 0.0) / n;
      }
      return s / n;
    }
    case Metric::Ssd: {
      double s = 0;
      if (d) d->resize(f.size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        const double e = static_cast<double>(m[i]) - f[i];
        s += e * e;
        if (d) (*d)[i] = 2 * e / n;
      }
      return s / n;
    }
    case Metric::Ncc: return ncc_cost(f, m, d);
    case Metric::Nmi: return nmi_cost(f, m, d, range);
  }
  return 0;
}

}  // namespace mf::nodes::registration
