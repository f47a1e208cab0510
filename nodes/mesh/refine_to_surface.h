// mesh.refine_to_surface: the atlas refinement of thesis chapter 5 — the mesh embedded in multi-level
// B-spline FFDs fitted so that labelled node sets land on their surfaces (skin on skin, bone on bone).
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct RefineIn {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Surface> surface, surface2;
};
struct RefineOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Table> errors;
  std::shared_ptr<const Scalars> stats;
};
struct RefineParams {
  std::string set = "skin", set2 = "bone";
  double spacing_mm = 25;  ///< first level's control spacing; halved per level (thesis 5.3.1)
  int levels = 3;
  int ffds_per_level = 3;
  int iterations = 20;  ///< L-BFGS-B iterations per FFD
  double bound_fraction = 0.4;
  double margin_fraction = 0.1;  ///< the FFD box: the mesh's bounding box grown by this on each side
  double max_distance_mm = 10;
  double smoothness = 0;
};

RefineOut refine_to_surface_run(const RefineIn& in, const RefineParams& p, const Context& ctx);
NodeType refine_to_surface_node();

}  // namespace mf::nodes::mesh
