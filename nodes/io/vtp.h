// VTK XML poly data (.vtp) for triangle surfaces, e.g. isosurfaces to view in ParaView.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads the polygons and triangle strips of a .vtp as triangles (polygons fanned from their first
/// point); vertices and lines are ignored. Throws mf::Error for a missing or corrupt file, or one
/// without polygons.
Surface read_vtp(const std::filesystem::path& path);

/// Writes a zlib-compressed binary .vtp with double points and triangle polygons.
void write_vtp(const Surface& surface, const std::filesystem::path& path);

}  // namespace mf::nodes::io
