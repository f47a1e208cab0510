// The unary (data) costs of an FFD cycle: for every control point and label, the metric of the fixed image
// against the warped moving image shifted by the label, over the control point's cell.
#pragma once
#include <array>
#include <vector>

#include "nodes/register/metric.h"
#include "nodes/register/pmi.h"
#include "nodes/types/image.h"

namespace mf::nodes::registration {

/// unary[p * L + l] = metric of fixed(x) against warped(x + d_l) over the working-grid voxels x within
/// `support` control spacings of control point p along each lattice axis (inside the mask, when given),
/// each voxel weighted by the cubic B-spline basis of its offset from p (how much p's coefficient moves
/// it; Glocker et al. 2008): sad/ssd as the weighted mean, ncc as -weighted correlation, nmi as -NMI of a
/// 16-bin weighted joint histogram. support 0.5 is p's own cell; 1 or more lets a point on a sharp edge see
/// the texture that fixes its motion along the edge (the aperture problem). `fixed`, `warped` and `mask`
/// share one grid. Control points whose window holds too few voxels (< 8) get zero cost for every label,
/// so the smoothness alone decides them. Parallel: SAD, SSD and pointwise MI on a lattice of the grid's
/// orientation (the registration's) as separable sums over image rows, everything else window by window.
/// With `pmi`, `metric` is ignored and the cost is the window's weighted mean of pmi(fixed, warped).
std::vector<float> data_cost(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                             const std::vector<std::array<float, 3>>& labels, Metric metric, double support = 0.5,
                             const PmiTable* pmi = nullptr);

}  // namespace mf::nodes::registration
