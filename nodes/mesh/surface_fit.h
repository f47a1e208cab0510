// One elementary B-spline FFD fitted by L-BFGS-B so that chosen mesh nodes land on their surfaces (thesis
// section 5.2.2: point-to-surface distance, eq. 5.1; control displacements bounded by 0.4 spacing so the
// FFD is diffeomorphic). The forward map: points are moved, x -> x + u(x).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/mesh/surface_locator.h"
#include "nodes/types/grid.h"

namespace mf::nodes::mesh {

using Point = std::array<double, 3>;

/// Nodes (indices into the point array) to pull onto one surface.
struct FitTarget {
  const SurfaceLocator* surface = nullptr;
  std::vector<std::int64_t> nodes;
};

struct FfdFitOptions {
  double bound_fraction = 0.4;  ///< |control displacement| per axis <= this x the lattice spacing
  int iterations = 20;          ///< L-BFGS-B iterations
  double epsilon_mm = 0.05;     ///< the distance is sqrt(d^2 + eps^2) - eps: smooth at 0, |d| beyond
  /// Weight of the membrane term: the sum over lattice edges of |c_p - c_q|^2 / spacing^2 (the FFD's strain),
  /// divided by the fitted node count, in mm. Keeps control points that few nodes pin from swinging to their
  /// bounds and dragging unfitted nodes (and thin elements) with them.
  double smoothness = 0;
};

struct FfdFitResult {
  double energy_before = 0, energy_after = 0;  ///< mean smoothed distance over the fitted nodes, mm
  int iterations = 0;
};

/// The lattice with control points every `spacing_mm` over the axis-aligned box [lower, upper] (plus one
/// control layer beyond each face, as covering_lattice).
Grid box_lattice(const Point& lower, const Point& upper, double spacing_mm);

/// Fits one FFD on `lattice` to the targets, then moves every point by it. Points outside the lattice's
/// support do not move.
FfdFitResult fit_elementary_ffd(std::vector<Point>& points, const std::vector<FitTarget>& targets, const Grid& lattice,
                                const FfdFitOptions& options);

}  // namespace mf::nodes::mesh
