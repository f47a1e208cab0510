// STL triangle surfaces (binary written; binary or ASCII read), for CAD and 3D-printing tools.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads a binary or ASCII STL; corners with identical coordinates become one point (STL stores each
/// facet's corners on their own). Throws mf::Error for a missing, truncated or malformed file, a
/// coordinate that is not finite, or more facets than mf::max_memory() allows.
Surface read_stl(const std::filesystem::path& path);

/// Writes a binary STL (float32 corners, facet normals from the corners' right-hand order).
void write_stl(const Surface& surface, const std::filesystem::path& path);

}  // namespace mf::nodes::io
