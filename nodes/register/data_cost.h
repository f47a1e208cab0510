// The unary (data) costs of an FFD cycle: for every control point and label, the metric of the fixed image
// against the warped moving image shifted by the label, over the control point's cell.
#pragma once
#include <array>
#include <vector>

#include "nodes/register/metric.h"
#include "nodes/types/image.h"

namespace mf::nodes::registration {

/// unary[p * L + l] = metric of fixed(x) against warped(x + d_l) over the working-grid voxels x within half
/// a control spacing of control point p along each lattice axis (inside the mask, when given): sad/ssd as
/// the mean, ncc as -correlation, nmi as -NMI of a 16-bin joint histogram of the cell. `fixed`, `warped`
/// and `mask` share one grid. Control points whose cell holds too few voxels (< 8) get zero cost for every
/// label, so the smoothness alone decides them. Parallel over control points.
std::vector<float> data_cost(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                             const std::vector<std::array<float, 3>>& labels, Metric metric);

}  // namespace mf::nodes::registration
