#include "nodes/mesh/register_mesh.h"

#include "framework/registry.h"
#include "nodes/mesh/align.h"
#include "nodes/mesh/deform_known.h"
#include "nodes/mesh/label_nodes.h"
#include "nodes/mesh/node_distance.h"
#include "nodes/mesh/phantom.h"
#include "nodes/mesh/quality.h"
#include "nodes/mesh/refine_to_surface.h"
#include "nodes/mesh/repair.h"
#include "nodes/mesh/surface_distance.h"
#include "nodes/mesh/voxelize.h"
#include "nodes/mesh/warp.h"

namespace mf {

void register_mesh_nodes(Registry& r) {
  r.add(nodes::mesh::warp_node());
  r.add(nodes::mesh::quality_node());
  r.add(nodes::mesh::repair_node());
  r.add(nodes::mesh::surface_distance_node());
  r.add(nodes::mesh::voxelize_node());
  r.add(nodes::mesh::label_nodes_node());
  r.add(nodes::mesh::align_node());
  r.add(nodes::mesh::refine_to_surface_node());
  r.add(nodes::mesh::node_distance_node());
  r.add(nodes::mesh::deform_known_node());
  r.add(nodes::mesh::mesh_phantom_node());
}

}  // namespace mf
