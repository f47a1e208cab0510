// The boundary of a volume mesh: faces of its solid elements that no other element shares, outward.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

/// One boundary face: 3 or 4 mesh node indices (0-based) ordered so that the right-hand normal points
/// out of its element, and the element it bounds.
struct BoundaryFace {
  std::array<std::int64_t, 4> nodes{-1, -1, -1, -1};
  int count = 0;
  std::int64_t cell = -1;
};

/// The faces of hexahedra, wedges and tetrahedra (VTK face lists) that belong to exactly one element, in
/// element order. A face is matched by its set of distinct nodes, so a degenerate hexahedron's collapsed
/// face (fewer than 3 distinct nodes) is dropped and a wedge's triangle does not match a quad. When the
/// mesh has no volume elements, its triangles and quads are the boundary, as they are oriented.
std::vector<BoundaryFace> boundary_faces(const Mesh& mesh);

/// The sorted, distinct node indices of the boundary faces.
std::vector<std::int64_t> boundary_nodes(const Mesh& mesh);

/// The boundary as a triangle surface (quads split along their shorter diagonal), outward; its points
/// are the boundary nodes, `mesh_nodes[i]` the mesh node of surface point i.
struct BoundarySurface {
  Surface surface;
  std::vector<std::int64_t> mesh_nodes;
};
BoundarySurface boundary_surface(const Mesh& mesh);

}  // namespace mf::nodes::mesh
