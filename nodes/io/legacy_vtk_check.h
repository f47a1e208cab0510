// Checks a legacy .vtk unstructured grid's counts and cell lists before VTK reads it: VTK allocates what
// the counts say and walks the cell list without bounds, so a corrupt number becomes a huge allocation,
// a hang or a read past a buffer instead of an error.
#pragma once
#include <filesystem>

namespace mf::nodes::io {

/// Walks the file as VTK 9.1 will (ASCII or BINARY, cell formats before and after 5.0) and throws
/// mf::Error naming `path`, the line and the section when a count (POINTS n, CELLS n size, CELL_TYPES n,
/// the attribute and FIELD arrays of POINT_DATA/CELL_DATA) needs more bytes than the file has left or
/// more memory than mf::max_memory(), when a cell runs past the list or the offsets do not rise from 0 to
/// the connectivity's length, when CELLS and CELL_TYPES count different cells, or for a polyhedron (VTK
/// would read its node list as a face list). What it does not know (string arrays, unknown keywords) it
/// leaves to VTK.
void check_legacy_vtk(const std::filesystem::path& path);

}  // namespace mf::nodes::io
