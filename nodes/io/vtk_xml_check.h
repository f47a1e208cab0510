// Checks a VTK XML unstructured grid's or poly data's counts and data block sizes before VTK reads it: VTK
// trusts them, so a corrupt size becomes a huge allocation or a read past a buffer instead of an error.
#pragma once
#include <filesystem>

namespace mf::nodes::io {

/// The two VTK XML kinds with cell arrays: .vtu (one <Cells> section counted by NumberOfCells) and .vtp
/// (<Verts>, <Lines>, <Strips> and <Polys>, counted by NumberOfVerts, NumberOfLines, NumberOfStrips and
/// NumberOfPolys).
enum class VtkXmlKind { unstructured_grid, poly_data };

/// Throws mf::Error naming `path`, the line and the array when a <Piece>'s counts, a data array's header
/// (raw or base64, UInt32 or UInt64, compressed or not), its offset in the appended data or its length do
/// not fit the file, or when what VTK (and morphflow after it) would allocate is above mf::max_memory().
/// The offsets of each cell section are decoded, because their last value sizes its connectivity array.
void check_vtk_xml(const std::filesystem::path& path, VtkXmlKind kind);

}  // namespace mf::nodes::io
