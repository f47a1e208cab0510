// The mesh repair's energies over one local region and their gradient-ascent optimiser (thesis section
// 4.5.2 after Bucki et al. 2011): the regularity energy (eq. 4.18) and the quality energy (eq. 4.19), with
// analytic gradients of the corner Jacobians.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "nodes/mesh/jacobian.h"

namespace mf::nodes::mesh {

/// One region as the optimiser sees it, in local node ids: nodes 0 .. movable - 1 may move (each along
/// its own `projector`), the others are the fixed nodes of the region's elements.
struct RegionProblem {
  std::vector<Point3> x;                        ///< every node of the region's elements, length
  std::size_t movable = 0;                      ///< the first `movable` nodes may move
  std::vector<std::array<double, 9>> projector; ///< per movable node, row-major: a step s becomes P s
  std::vector<CellType> types;                  ///< the elements whose corner Jacobians the movable nodes change
  std::vector<std::int32_t> offsets{0}, nodes;  ///< element e uses nodes[offsets[e] .. offsets[e+1])
  std::vector<double> scale;                    ///< per element: its Jacobian unit (mean edge length^3 at the start)

  void add_element(CellType type, std::span<const std::int32_t> local_nodes);
};

/// The two energies: regularity on corner Jacobians / element scale (eq. 4.18, phi_k(t) = 1 - exp(-k t)),
/// quality on the corners' Jacobian ratios J / max |J| of their element (eq. 4.19, Psi_k(t) =
/// 1 - exp(k (JR_min - t))).
enum class RepairPhase { Regularity, Quality };

/// Counts over a region's elements.
struct RegionState {
  int invalid = 0;  ///< elements with a corner Jacobian <= 0
  int poor = 0;     ///< elements with JR < jr_min (the invalid ones included)
  double jr_min = std::numeric_limits<double>::infinity();  ///< smallest element JR
  /// Fewer invalid, then fewer poor, then a larger smallest JR.
  bool better_than(const RegionState& o) const;
};

/// Minus the log of what the phase's energy lacks to its maximum: log sum_j exp(-k t_j) over every corner
/// j of every element (maximising eq. 4.18 or 4.19 is minimising it; the log keeps large k finite).
/// When `ascent` is given it receives, per movable node, a positive multiple of the energy's gradient
/// (unprojected). `state` receives the region's counts.
double region_energy(const RegionProblem& p, const std::vector<Point3>& x, RepairPhase phase, double k,
                     double jr_min, std::vector<Point3>* ascent, RegionState* state);

struct RepairSchedule {
  double jr_min = 0.03;      ///< the quality target (thesis: 0.03, after ANSYS's 1/30)
  double max_step_mm = 0.1;  ///< largest node move per gradient step (thesis: 0.1 mm)
  int max_iterations = 50;   ///< gradient steps per region (thesis: 50)
};

struct RegionOutcome {
  int iterations = 0;
  RegionState start, best;
  bool fixed() const { return best.invalid == 0 && best.poor == 0; }
};

/// Gradient ascent of the regularity energy until no corner Jacobian is <= 0, then of the quality energy
/// until every JR is above jr_min (with a small margin), at most `budget` steps, each moving no node by
/// more than max_step_mm; k grows as the thesis says. Stops early when no step improves the energy at
/// the largest k. Leaves p.x at the best state reached (RegionState::better_than), never worse than the
/// start.
RegionOutcome optimise_region(RegionProblem& p, const RepairSchedule& s, int budget);

}  // namespace mf::nodes::mesh
