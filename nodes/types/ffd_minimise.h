// Bounded minimisation over one elementary FFD's coefficients, shared by the atlas mesh's fit to its surfaces
// (thesis section 5.2.2) and the registration's continuous refinement: L-BFGS-B from zero, every coefficient
// within bound_fraction x the lattice spacing along its axis (0.4: the FFD is diffeomorphic). Included only
// by those two sources (it brings in LBFGSpp and Eigen).
#pragma once
#include <LBFGSB.h>

#include <Eigen/Core>
#include <stdexcept>

#include "nodes/types/grid.h"

namespace mf {

struct FfdMinimisation {
  double energy_before = 0;  ///< at zero coefficients
  int iterations = 0;
};

/// `energy(c, gradient)` returns E(c) and fills its gradient; it must keep the best point it has evaluated,
/// because a line search that gives up (a flat or kinked energy near the optimum) ends the minimisation
/// there, and the solver's last point may be a worse trial.
template <class Energy>
FfdMinimisation minimise_bounded_ffd(Energy& energy, const Grid& lattice, double bound_fraction, int iterations,
                                     double gradient_tolerance) {
  const Eigen::Index n = 3 * lattice.voxel_count();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n), lower(n), upper(n), gradient(n);
  for (Eigen::Index p = 0; p < n; ++p) {
    const double bound = bound_fraction * lattice.spacing[p % 3];
    lower[p] = -bound, upper[p] = bound;
  }
  FfdMinimisation out;
  out.energy_before = energy(c, gradient);
  LBFGSpp::LBFGSBParam<double> param;
  param.max_iterations = iterations;
  param.epsilon = gradient_tolerance;
  param.epsilon_rel = 0;
  LBFGSpp::LBFGSBSolver<double> solver(param);
  double value = 0;
  try {
    out.iterations = solver.minimize(energy, c, value, lower, upper);
  } catch (const std::runtime_error&) {
    out.iterations = iterations;
  }
  return out;
}

}  // namespace mf
