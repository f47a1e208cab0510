// The in-memory form shared by the image file formats: a grid plus interleaved float32 components.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "framework/error.h"
#include "nodes/types/grid.h"

namespace mf::nodes::io {

/// A volume as stored in a file: voxel order as in the file (x fastest), world geometry in RAS mm,
/// `components` values per voxel, interleaved. Vector components are as stored in the file.
struct Volume {
  Grid grid;
  int components = 1;
  std::vector<float> data;
  double units_to_mm = 1.0;  ///< what the file declares its lengths to be in, e.g. 1000 for metres
};

/// The most components per voxel a reader accepts; a header asking for more is taken as corrupt (a
/// displacement field has 3, a tensor 6 or 9).
constexpr std::int64_t kMaxComponents = 16;

/// Deflate's largest expansion (zlib: 1032:1): `n` compressed bytes never hold more than this times `n`.
constexpr std::uint64_t kMaxDeflateRatio = 1032;

/// Throws mf::Error("cannot open ...") unless `path` is an existing regular file.
void require_file(const std::filesystem::path& path);

/// Throws mf::Error (mf::require_memory) unless a volume of `dims` x `components` values, read into
/// float32 while `stored_bytes` per value are held as stored, fits the memory limit. Call it with the
/// header's numbers before anything sized by them is allocated.
void require_volume_memory(const std::filesystem::path& path, const std::array<std::int64_t, 3>& dims,
                           std::int64_t components, int stored_bytes);

/// The error for an allocation that failed even though the header's size passed the memory limit
/// (readers turn std::bad_alloc into it, so a user never sees "std::bad_alloc").
Error out_of_memory(const std::filesystem::path& path);

/// Whether a grid's direction columns are orthonormal (so a NIfTI qform can hold it).
bool is_orthonormal(const Grid& grid, double tolerance = 1e-6);

/// Determinant of a grid's direction matrix (negative: the voxel axes are left-handed in RAS).
double direction_determinant(const Grid& grid);

/// The grid whose voxel (i, j, k) is `grid`'s voxel (i, j, dims[2] - 1 - k): same world positions,
/// third axis reversed.
Grid reverse_slices(const Grid& grid);

/// Reverses the slice order of interleaved voxel data in place (pairs with reverse_slices).
void reverse_slice_data(const Grid& grid, int components, std::vector<float>& data);

/// A grid from a 3x4 voxel-to-world map (columns = axis steps, last column = origin), world mm.
/// Throws mf::Error naming `path` if an axis has zero length or a number is not finite.
Grid grid_from_affine(const std::array<std::int64_t, 3>& dims, const double (&affine)[3][4], const std::string& path);

}  // namespace mf::nodes::io
