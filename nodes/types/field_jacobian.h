// The Jacobian determinant of a displacement field at its own samples. A trilinear interpolant has kinks at
// its nodes, so there the derivative is taken by central differences (one-sided at the faces), which is how
// elastix's spatialJacobian and the benchmark kits' scorers measure a field.
#pragma once
#include <vector>

#include "nodes/types/image.h"

namespace mf {

/// det(I + du/dx) at every voxel of u's grid (world derivatives: the grid's spacing and direction are
/// applied; zero derivative along an axis of one voxel). Parallel over rows.
std::vector<float> field_determinants(const Field& u);

}  // namespace mf
