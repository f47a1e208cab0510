// mesh.repair: untangles invalid elements and lifts poor ones (JR < 0.03) by moving only the nodes of
// local regions around them (thesis section 4.5.2, after Bucki et al. 2011).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct RepairIn {
  std::shared_ptr<const Mesh> mesh;
};
struct RepairOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct RepairParams {
  double jr_min = 0.03;       ///< thesis: 0.03 (ANSYS's 1/30)
  double max_step_mm = 0.1;   ///< thesis: 0.1 mm per gradient step
  int max_iterations = 50;    ///< thesis: 50 per region
  int max_rings = 2;          ///< rings of neighbour nodes a stalled region may grow by
  std::vector<std::string> surface_sets;  ///< node sets that stay on the mesh's boundary surface
  std::string surface_motion = "slide";   ///< slide | fixed
  std::string on_failure = "warn";        ///< warn | error
};

RepairOut repair_run(const RepairIn& in, const RepairParams& p, const Context& ctx);
NodeType repair_node();

}  // namespace mf::nodes::mesh
