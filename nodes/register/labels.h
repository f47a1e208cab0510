// The displacement labels of one FFD cycle (thesis section 4.3): zero plus n steps along each of +-x, +-y, +-z.
#pragma once
#include <array>
#include <vector>

#include "nodes/types/grid.h"

namespace mf::nodes::registration {

/// 6n + 1 world-mm displacements: label 0 is zero, then for each lattice axis a (its world direction) and
/// sign, k/n * range_mm[a] for k = 1..n. Axes of one control layer (2D) get no labels.
std::vector<std::array<float, 3>> axis_labels(const Grid& lattice, int n, const std::array<double, 3>& range_mm);

}  // namespace mf::nodes::registration
