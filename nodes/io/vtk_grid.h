// Conversion between Mesh and VTK's unstructured grid, shared by the .vtu and legacy .vtk formats.
#pragma once
#include <string>

#include "nodes/types/mesh.h"

class vtkUnstructuredGrid;

namespace mf::nodes::io {

/// Prefixes of the uint8 mask arrays (1 = member) that hold node and element sets in VTK files, so
/// that ParaView can threshold them: point data "node_set:NAME", cell data "element_set:NAME".
inline constexpr const char* kNodeSetPrefix = "node_set:";
inline constexpr const char* kElementSetPrefix = "element_set:";

/// Fills `grid` with double points, the cells, point and cell data (double arrays) and the set masks.
void mesh_to_grid(const Mesh& mesh, vtkUnstructuredGrid* grid);

/// The mesh in `grid` (read from `path`, named in errors): set masks become sets again, other numeric
/// arrays become data arrays. Throws mf::Error for cell types other than hexahedron, wedge, tetra,
/// triangle and quad.
Mesh grid_to_mesh(vtkUnstructuredGrid* grid, const std::string& path);

}  // namespace mf::nodes::io
