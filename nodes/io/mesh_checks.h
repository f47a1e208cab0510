// What every mesh reader does after parsing: scale to mm, validate, and warn about inverted elements.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "framework/context.h"
#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Throws mf::Error when the mesh read from `path` has no nodes or no elements: a zero-byte or wrong file
/// reads as one. Callers skip it when the read option allow_empty is true.
void require_not_empty(const Mesh& mesh, const std::filesystem::path& path);

/// Solid elements whose smallest corner Jacobian is <= 0 (inverted or degenerate), by cell index.
std::vector<std::int64_t> inverted_elements(const Mesh& mesh);

/// The warning for a mesh with inverted elements, e.g. "warning: 'a.inp': 2 of 10 elements are
/// inverted or degenerate (a corner Jacobian <= 0), the first is element 4 (1-based)", then "\nhelp: "
/// and the fix; empty when there are none.
std::string inverted_warning(const Mesh& mesh, const std::filesystem::path& path);

/// Multiplies the coordinates by `scale`, sorts and de-duplicates every set, validates the mesh, and
/// logs inverted_warning to `ctx` (elements are never flipped).
void finish_mesh(Mesh& mesh, const std::filesystem::path& path, double scale, const Context& ctx);

/// Sorted, de-duplicated copy of an index list.
std::vector<std::int64_t> sorted_unique(std::vector<std::int64_t> ids);

}  // namespace mf::nodes::io
