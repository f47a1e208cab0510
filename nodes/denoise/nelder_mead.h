// A small deterministic Nelder-Mead simplex minimiser inside box bounds (the optimiser's local refinement).
#pragma once
#include <functional>
#include <vector>

namespace mf::nodes::denoise {

struct NelderMeadResult {
  std::vector<double> x;
  double f = 0.0;
  int evaluations = 0;
  bool converged = false;  ///< simplex shrank below the tolerances before max_evaluations
};

/// Minimises f from x0 with initial steps `step` (one per coordinate), points clamped to [lower, upper].
/// Standard coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2). Stops when the spread of
/// f over the simplex is below f_tolerance (absolute) and every vertex is within x_tolerance of the best,
/// or after max_evaluations.
NelderMeadResult nelder_mead(const std::function<double(const std::vector<double>&)>& f, std::vector<double> x0,
                             const std::vector<double>& step, const std::vector<double>& lower,
                             const std::vector<double>& upper, int max_evaluations, double f_tolerance,
                             double x_tolerance);

}  // namespace mf::nodes::denoise
