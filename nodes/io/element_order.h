// Element node orders of the FE formats versus VTK's, and ANSYS-style degenerate hexahedra.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Abaqus C3D6 and FEBio penta6 list the (1,2,3) triangle counter-clockwise seen from (4,5,6); VTK lists
/// it clockwise. Swapping nodes 2<->3 and 5<->6 converts either way (the permutation is its own inverse).
/// Hexahedra (C3D8, hex8) and tetrahedra (C3D4, tet4) have VTK's order already.
std::vector<std::int64_t> swap_wedge_handedness(const std::vector<std::int64_t>& nodes);

/// The element an 8-node ANSYS-style hexahedron stands for, in VTK order. Distinct nodes: a hexahedron.
/// Wedges and tetrahedra are stored collapsed (I J K K M N O O and I J K K M M M M, or any rotation of
/// those patterns); the result keeps the element's orientation. `problem` is set (and the result
/// empty) for a pyramid or any other pattern of repeated nodes.
struct SolidElement {
  CellType type = CellType::Hexahedron;
  std::vector<std::int64_t> nodes;
  std::string problem;
};
SolidElement from_degenerate_hex(const std::array<std::int64_t, 8>& nodes);

/// A VTK-ordered solid as 8 ANSYS node ids: wedges as I J K K M N O O, tetrahedra as I J K K L L L L.
std::array<std::int64_t, 8> to_degenerate_hex(CellType type, const std::int64_t* nodes);

}  // namespace mf::nodes::io
