// Intensity similarity metrics on paired samples, as costs to minimise, with their derivative with respect
// to every moving sample (so a registration gets dC/dp by the chain rule through the moving image).
#pragma once
#include <string>
#include <vector>

namespace mf::nodes::registration {

enum class Metric { Sad, Ssd, Ncc, Nmi };

/// "sad", "ssd", "ncc", "nmi".
Metric metric_from_name(const std::string& name);
const char* metric_name(Metric m);

/// The NMI joint histogram: `bins` per axis over each image's intensity range. Fixed samples are binned
/// hard, moving samples by a cubic B-spline Parzen window (Mattes 2003), so NMI is differentiable.
struct HistogramRange {
  int bins = 64;
  double fixed_min = 0, fixed_max = 1, moving_min = 0, moving_max = 1;
};

/// The cost of fixed samples `f` against moving samples `m` (same length, >= 1), lower is better:
///   sad = mean |f - m|, ssd = mean (f - m)^2, ncc = -Pearson correlation (-1 best),
///   nmi = -(H(F) + H(M)) / H(F, M) (Studholme 1999; -2 best, -1 independent).
/// If `dcost_dm` is given it receives dC/dm_i for every sample (sad: the subgradient, 0 where f = m).
double metric_cost(Metric metric, const std::vector<float>& f, const std::vector<float>& m,
                   std::vector<double>* dcost_dm, const HistogramRange& range = {});

}  // namespace mf::nodes::registration
