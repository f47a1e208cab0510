// mesh.align: a rigid, similarity or affine map of a mesh that brings a node set onto a surface (ICP),
// started from landmark pairs or from principal axes.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct AlignIn {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Surface> surface;
};
struct AlignOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct AlignParams {
  std::string set = "skin";
  std::string transform = "similarity";  ///< rigid | similarity | affine
  std::vector<double> landmarks;         ///< node index, x, y, z (world mm), repeated
  std::string start = "auto";            ///< auto (landmarks, else principal axes) | current
  int iterations = 100;
  double trim_fraction = 0.1;  ///< the worst matches dropped at each ICP step
};

/// A 3x4 row-major map x -> A x + t.
using Affine = std::array<double, 12>;
std::array<double, 3> map_point(const Affine& m, const std::array<double, 3>& x);

/// The best map of `from` onto `to` in the least-squares sense: rigid or similarity by Umeyama (1991),
/// affine by linear least squares. Throws if the points cannot determine it (too few, collinear).
Affine fit_map(const std::vector<std::array<double, 3>>& from, const std::vector<std::array<double, 3>>& to,
               const std::string& kind);

AlignOut align_run(const AlignIn& in, const AlignParams& p, const Context& ctx);
NodeType align_node();

}  // namespace mf::nodes::mesh
