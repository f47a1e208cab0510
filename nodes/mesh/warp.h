// mesh.warp: moves every node of a mesh through a transform (atlas mesh -> patient), topology untouched.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf::nodes::mesh {

struct WarpIn {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Transform> transform;
};
struct WarpOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct WarpParams {
  std::string sampling = "exact";  ///< exact | field
  std::string outside = "error";   ///< error | keep
};

/// Which nodes lie outside a grid's extent (voxel boxes: continuous index in [-0.5, dims - 0.5]).
std::vector<std::size_t> nodes_outside(const std::vector<std::array<double, 3>>& points, const Grid& grid);

WarpOut warp_run(const WarpIn& in, const WarpParams& p, const Context& ctx);
NodeType warp_node();

}  // namespace mf::nodes::mesh
