// Checks a VTK XML unstructured grid's counts and data block sizes before VTK reads it: VTK trusts them,
// so a corrupt size becomes a huge allocation or a read past a buffer instead of an error.
#pragma once
#include <filesystem>

namespace mf::nodes::io {

/// Throws mf::Error naming `path`, the line and the array when NumberOfPoints/NumberOfCells, a data array's
/// header (raw or base64, UInt32 or UInt64, compressed or not), its offset in the appended data or its
/// length do not fit the file, or when what VTK would allocate is above mf::max_memory(). The cell offsets
/// are decoded, because their last value sizes the connectivity array.
void check_vtu(const std::filesystem::path& path);

}  // namespace mf::nodes::io
