// MetaImage volumes (.mha, .mhd + .raw): read by our own checked parser, written through VTK's MetaIO;
// files are LPS, memory is RAS.
#pragma once
#include <filesystem>

#include "nodes/io/volume.h"

namespace mf::nodes::io {

/// Reads a 2D or 3D MetaImage of any element type into float32, file voxel order. The ITK geometry
/// (LPS: Offset, ElementSpacing, TransformMatrix listing each axis's direction in turn) becomes RAS
/// by negating x and y. Components are returned as stored. The header is checked before anything is
/// allocated (read_metaimage_header); a data file must lie in the header's folder unless
/// `allow_outside_data` (locate_metaimage_data). MetaIO is not used for reading: it loops for ever on
/// some headers and prints its complaints to std::cerr. Throws mf::Error for a missing header or data
/// file, a corrupt or unsupported header, truncated data, or a 4th dimension longer than 1; never
/// std::bad_alloc.
Volume read_metaimage(const std::filesystem::path& path, bool allow_outside_data = false);

/// Writes float32 in ITK's convention. A .mha path gets one zlib-compressed file; a .mhd path gets
/// the header and an uncompressed `<stem>.raw` beside it, which its ElementDataFile names.
/// `raw_path`, if given, is where the .raw data really goes (for atomic writes); the header still
/// names the .raw beside the final .mhd, `final_raw_name`.
void write_metaimage(const Volume& volume, const std::filesystem::path& path,
                     const std::filesystem::path& raw_path = {}, const std::string& final_raw_name = {});

/// The .raw file a .mhd header of this name writes beside itself.
std::filesystem::path raw_path_for(const std::filesystem::path& mhd_path);

}  // namespace mf::nodes::io
