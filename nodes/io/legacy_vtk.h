// Legacy VTK files (.vtk) holding an unstructured grid.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads a legacy .vtk UNSTRUCTURED_GRID (ASCII or binary, versions 2 to 5.1). Sets come from the
/// node_set:/element_set: mask arrays. Throws mf::Error for a missing or corrupt file, another
/// dataset type (polydata, structured points, ...) or an unsupported cell type.
Mesh read_legacy_vtk(const std::filesystem::path& path);

/// Writes a binary legacy file, version 4.2 (readable by older tools such as meshio and ParaView 5.8).
void write_legacy_vtk(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace mf::nodes::io
