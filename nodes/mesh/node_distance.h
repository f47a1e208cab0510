// mesh.node_distance: per-node distance between two meshes of one topology (a morphed mesh and its truth).
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct NodeDistanceIn {
  std::shared_ptr<const Mesh> mesh, reference;
};
struct NodeDistanceOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct NodeDistanceParams {
  std::string node_set;          ///< "" = the nodes chosen by `nodes`
  std::string nodes = "all";     ///< all | boundary, when node_set is empty
  std::string array = "node_error";
};

NodeDistanceOut node_distance_run(const NodeDistanceIn& in, const NodeDistanceParams& p, const Context& ctx);
NodeType node_distance_node();

}  // namespace mf::nodes::mesh
