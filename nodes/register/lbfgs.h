// A small unconstrained L-BFGS minimiser (Nocedal & Wright 2006, alg. 7.4) with Armijo backtracking,
// for the few parameters of a global transform.
#pragma once
#include <functional>
#include <vector>

namespace mf::nodes::registration {

struct LbfgsOptions {
  int max_iterations = 100;
  int memory = 7;
  double first_step = 1.0;     ///< length of the first (steepest-descent) step, in x's units
  double min_step = 1e-3;      ///< stop when a line search's accepted step moves x by less than this
  double tolerance = 1e-7;     ///< stop when the relative decrease of f over 5 iterations is below this
};

/// Cost at x; fills the gradient.
using CostFunction = std::function<double(const std::vector<double>& x, std::vector<double>& gradient)>;

/// Minimises f from x (updated in place); returns the number of iterations. `before_iteration` may throw
/// (cancellation).
int lbfgs_minimise(const CostFunction& f, std::vector<double>& x, const LbfgsOptions& options,
                   const std::function<void()>& before_iteration = {});

}  // namespace mf::nodes::registration
