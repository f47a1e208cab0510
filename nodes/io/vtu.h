// VTK XML unstructured grids (.vtu).
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads a .vtu (any encoding or compression VTK 9.1 reads). Sets come from the node_set:/element_set:
/// mask arrays. Throws mf::Error for a missing or corrupt file or an unsupported cell type.
Mesh read_vtu(const std::filesystem::path& path);

/// Writes a zlib-compressed binary .vtu with double points, data arrays and set masks.
void write_vtu(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace mf::nodes::io
