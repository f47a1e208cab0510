// Abaqus input files (.inp): nodes, linear solid elements, node and element sets.
#pragma once
#include <filesystem>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// Reads *NODE, *ELEMENT (TYPE=C3D8, C3D8R, C3D8I, C3D8H, C3D6, C3D4 and their H/T variants; wedges
/// reordered to VTK), *NSET and *ELSET (id lists, set names, GENERATE), the NSET=/ELSET= parameters of
/// *NODE and *ELEMENT, *INCLUDE, comments (**), keyword and data continuation lines, and 1-based (or any)
/// ids. Everything else (materials, steps, ...) is skipped. A flat file or a single untransformed part
/// only. Throws mf::Error with file:line for malformed lines, unknown element types and unknown ids.
Mesh read_abaqus(const std::filesystem::path& path);

/// Writes *NODE, one *ELEMENT block per run of same-type cells (C3D8, C3D6, C3D4), *NSET and *ELSET,
/// with ids = 1-based indices. Point and cell data are not written (the format has no place for them);
/// triangles and quads cannot be written (mf::Error).
void write_abaqus(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace mf::nodes::io
