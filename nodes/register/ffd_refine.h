// The continuous end of an FFD level: one more elementary FFD on the level's lattice whose coefficients are
// minimised by L-BFGS-B over the level's own energy (data term plus the smoothness on total displacements),
// bounded by 0.4 spacing per axis like the labels, so the FFD stays diffeomorphic. On smooth deformations
// the discrete cycles stop well above their own energy's minimum (this step lowers it by 8-30% on the
// regbench phantoms: bench/RESULTS.md, "Registration, fourth run"): each label moves one control point
// along one axis by one of n steps, where this step moves every control point at once, in any direction.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "nodes/register/metric.h"
#include "nodes/register/mrf.h"
#include "nodes/types/bspline.h"
#include "nodes/types/image.h"

namespace mf::nodes::registration {

struct RefineOptions {
  int iterations = 50;          ///< L-BFGS-B iterations at most
  std::int64_t samples = 50000; ///< random points of the working grid (in the mask) the data term is averaged over
  double bound_fraction = 0.4;  ///< |coefficient| per axis <= this x the lattice spacing
  Metric metric = Metric::Sad;  ///< sad (smoothed: sqrt(r^2 + eps^2)) or ssd
  std::uint64_t seed = 1;       ///< the sample positions' generator (fixed: the same inputs give the same FFD)
};

struct RefineResult {
  std::shared_ptr<BSplineField> ffd;
  double energy_before = 0, energy_after = 0;
  int iterations = 0;
  int evaluations = 0;  ///< energy evaluations, line searches included
};

/// Minimises E(c) = K * mean_i rho(warped(x_i + v_c(x_i)) - fixed(x_i)) + sum_e w_e |(u_p + c_p) - (u_q + c_q)|^2
/// over the coefficients c of an FFD v_c on `lattice`, from c = 0. x_i are `samples` random points of the
/// working grid (fixed and warped share it; inside `mask` when given), both images cubic; K is the number
/// of control points whose cell holds a sample, so the data term is on the scale of the MRF's sum of cell
/// means; u_p (`node_offset`) and w_e (`edge_weight`, over `graph`'s edges) are the level's smoothness term.
RefineResult refine_elementary(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                               const MrfGraph& graph, const std::vector<float>& edge_weight,
                               const std::vector<std::array<float, 3>>& node_offset, const RefineOptions& options);

}  // namespace mf::nodes::registration
