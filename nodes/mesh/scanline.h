// Inside test of a closed triangle surface at every voxel centre of a grid, by crossings along x rows.
#pragma once
#include <vector>

#include "nodes/types/grid.h"
#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

/// Parity: inside where a row crosses the surface an odd number of times before the voxel (needs no
/// orientation). NonZero: inside where the winding number is not 0 (consistent orientation; overlapping
/// closed parts are unioned).
enum class InsideRule { Parity, NonZero };

/// 1 at the voxel centres of `grid` inside the surface, else 0 (grid.voxel_count() values, x fastest).
/// Works in the grid's index space (any direction matrix): each triangle is projected on the (j, k)
/// plane with its vertices snapped to 1/65536 voxel, and the row through (j, k) counts it when the point
/// is inside the projection, decided exactly in integers; a row through a vertex or an edge is decided by
/// a symbolic perturbation of the row (j + e, k + e^2), so a closed surface is crossed a consistent number
/// of times whatever its vertices lie on. Parallel over k slices. Throws mf::Error when a surface point
/// lies more than 2^40 voxels from the grid.
std::vector<float> inside_mask(const Surface& surface, const Grid& grid, InsideRule rule);

}  // namespace mf::nodes::mesh
