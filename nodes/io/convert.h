// Whole-file operations behind `morphflow convert` and `morphflow info`.
#pragma once
#include <filesystem>
#include <string>

#include "framework/registry.h"
#include "nodes/types/grid.h"

namespace mf::nodes::io {

/// Reads a file with the readers Registry::readers_for selects (by extension, else by content),
/// whatever the value type: where several types share a format (an image and a field in .nii), the
/// first reader that accepts the file wins. Throws mf::Error naming the readable formats when none
/// fits, or, if none accepts the file, the first error that is not a TypeMismatch (else the first).
/// Warnings go to `ctx`.
ValuePtr read_any(const Registry& registry, const std::filesystem::path& path, const ReadOptions& options = {},
                  const Context& ctx = null_context());

/// Converts `in` to the format of `out`'s extension, keeping the world position of every voxel and
/// node, the element orientation and the sets. `scale` multiplies every length read (coordinates,
/// spacing, origin, displacements), e.g. 1000 for a mesh in metres. Throws mf::Error if `out`'s format
/// cannot hold the value (e.g. an image to .vtu).
void convert_file(const Registry& registry, const std::filesystem::path& in, const std::filesystem::path& out,
                  double scale = 1.0, const Context& ctx = null_context());

/// A multi-line summary. Image/field: dims, spacing, origin, direction, nearest axis codes, value range
/// (or largest displacement). Mesh: node and element counts per type, sets, data arrays, bounding box,
/// corner Jacobian and scaled Jacobian ranges and the number of inverted elements. Lengths in mm as
/// read (a mesh in metres is described in metres).
std::string describe_file(const Registry& registry, const std::filesystem::path& path, const Context& ctx = null_context());

/// The same summary for a value already in memory.
std::string describe_value(const Value& value);

/// Nearest-axis codes of a direction matrix in RAS, as nibabel's aff2axcodes gives them: "RAS" when
/// voxel i runs towards Right, j towards Anterior, k towards Superior.
std::string axis_codes(const Grid& grid);

}  // namespace mf::nodes::io
