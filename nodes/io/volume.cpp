#include "nodes/io/volume.h"

#include <algorithm>
#include <cmath>

#include "framework/memory_limit.h"

namespace mf::nodes::io {

void require_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return;
  if (std::filesystem::exists(path, ec))
    throw Error("cannot open '" + path.string() + "': it is not a regular file", "give the path of a file");
  throw Error("cannot open '" + path.string() + "': no such file",
              "check the path; relative paths start from the working directory");
}

void require_volume_memory(const std::filesystem::path& path, const std::array<std::int64_t, 3>& dims,
                           std::int64_t components, int stored_bytes) {
  const auto n = checked_product({static_cast<std::uint64_t>(dims[0]), static_cast<std::uint64_t>(dims[1]),
                                  static_cast<std::uint64_t>(dims[2]), static_cast<std::uint64_t>(components)});
  std::optional<std::uint64_t> bytes;
  if (n && *n <= UINT64_MAX / static_cast<std::uint64_t>(4 + stored_bytes)) bytes = *n * (4 + stored_bytes);
  require_memory(bytes, std::string("'") + path.string() + "' (header: " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                            " x " + std::to_string(dims[2]) + " voxels, " + std::to_string(components) +
                            (components == 1 ? " component" : " components") + " of " + std::to_string(stored_bytes) +
                            (stored_bytes == 1 ? " byte" : " bytes") + ", read into float32)");
}

Error out_of_memory(const std::filesystem::path& path) {
  return Error("cannot read '" + path.string() + "': the machine ran out of memory",
               "close other programs, or set a lower --max-memory so that large files are refused up front");
}

bool is_orthonormal(const Grid& grid, double tolerance) {
  const auto& d = grid.direction;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double dot = d[a] * d[b] + d[3 + a] * d[3 + b] + d[6 + a] * d[6 + b];
      if (std::abs(dot - (a == b ? 1.0 : 0.0)) > tolerance) return false;
    }
  return true;
}

double direction_determinant(const Grid& grid) {
  const auto& d = grid.direction;
  return d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) + d[2] * (d[3] * d[7] - d[4] * d[6]);
}

Grid reverse_slices(const Grid& grid) {
  Grid out = grid;
  auto last = grid.to_world({0, 0, static_cast<double>(grid.dims[2] - 1)});
  out.origin = last;
  for (int r = 0; r < 3; ++r) out.direction[3 * r + 2] = -grid.direction[3 * r + 2];
  return out;
}

void reverse_slice_data(const Grid& grid, int components, std::vector<float>& data) {
  const std::size_t slice = static_cast<std::size_t>(grid.dims[0] * grid.dims[1]) * components;
  const auto n = grid.dims[2];
  for (std::int64_t k = 0; k < n / 2; ++k)
    std::swap_ranges(data.begin() + k * slice, data.begin() + (k + 1) * slice, data.begin() + (n - 1 - k) * slice);
}

Grid grid_from_affine(const std::array<std::int64_t, 3>& dims, const double (&affine)[3][4], const std::string& path) {
  Grid g;
  g.dims = dims;
  for (int c = 0; c < 3; ++c) {
    double len = std::sqrt(affine[0][c] * affine[0][c] + affine[1][c] * affine[1][c] + affine[2][c] * affine[2][c]);
    if (!(len > 0) || !std::isfinite(len))
      throw Error("'" + path + "' has a zero or invalid voxel spacing along axis " + std::to_string(c),
                  "the file's orientation matrix is corrupt; fix its header");
    g.spacing[c] = len;
    for (int r = 0; r < 3; ++r) g.direction[3 * r + c] = affine[r][c] / len;
  }
  for (int r = 0; r < 3; ++r) {
    if (!std::isfinite(affine[r][3]))
      throw Error("'" + path + "' has an invalid origin (coordinate " + std::to_string(r) + " is not a number)",
                  "the file's orientation matrix is corrupt; fix its header");
    g.origin[r] = affine[r][3];
  }
  return g;
}

}  // namespace mf::nodes::io
