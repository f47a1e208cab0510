// Reads and checks a NIfTI-1 or NIfTI-2 header ourselves, so that VTK only ever sees files it can read.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>

namespace mf::nodes::io {

/// What the reader needs of a NIfTI header, after read_nifti_header checked it.
struct NiftiLayout {
  int version = 1;                     ///< 1 (348-byte header) or 2 (540-byte header)
  std::array<std::int64_t, 3> dims{};  ///< voxels along i, j, k (1 past dim[0])
  std::int64_t components = 1;         ///< values per voxel: dim[5] times the datatype's (2 complex, 3 RGB)
  int bytes_per_value = 4;             ///< of one stored component
  std::uint64_t vox_offset = 0;        ///< where the voxel data starts in the (decompressed) stream
  std::uint64_t data_bytes = 0;        ///< the voxel data the header implies
  bool compressed = false;             ///< a gzip stream (.nii.gz), not plain bytes
};

/// Reads the header of a .nii or .nii.gz (either byte order; only the header's bytes are decompressed)
/// and checks what VTK would trust blindly: sizeof_hdr and magic, dim, datatype and bitpix, vox_offset,
/// the memory the volume needs (mf::require_memory) and, where it can be known without decompressing,
/// the file's length. Throws mf::Error naming the file, the field and its value. Dimension rules (2D or
/// 3D, components in dim[5]) are checked here too, so that one place says what morphflow reads.
NiftiLayout read_nifti_header(const std::filesystem::path& path);

}  // namespace mf::nodes::io
