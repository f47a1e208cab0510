// VTK XML poly data (.vtp) for triangle surfaces, e.g. isosurfaces to view in ParaView.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads the polygons and triangle strips of a .vtp as triangles (polygons fanned from their first
/// point); vertices and lines are ignored. Throws mf::Error for a missing or corrupt file (its counts and
/// data sizes are checked before VTK reads it: check_vtk_xml), a coordinate that is not finite, or a file
/// without polygons.
Surface read_vtp(const std::filesystem::path& path);

/// Writes a zlib-compressed binary .vtp with double points and triangle polygons.
void write_vtp(const Surface& surface, const std::filesystem::path& path);

}  // namespace mf::nodes::io
