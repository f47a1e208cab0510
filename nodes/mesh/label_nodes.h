// mesh.label_nodes: a named node set from one rule (boundary, near a surface, of an element set or attribute).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct LabelNodesIn {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Surface> surface;
};
struct LabelNodesOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct LabelNodesParams {
  std::string set;                 ///< name of the node set written (replaces one of that name)
  std::string rule = "boundary";   ///< boundary | near_surface | element_set | cell_value
  double distance_mm = 2.0;        ///< near_surface: at most this far from the surface
  std::string among = "boundary";  ///< near_surface: boundary | all, the nodes tested
  std::string element_set;         ///< element_set: its name
  std::string array;               ///< cell_value: the cell data array
  double value = 0.0;              ///< cell_value: the attribute value
  std::vector<std::string> exclude;  ///< node sets whose nodes are left out
};

LabelNodesOut label_nodes_run(const LabelNodesIn& in, const LabelNodesParams& p, const Context& ctx);
NodeType label_nodes_node();

}  // namespace mf::nodes::mesh
