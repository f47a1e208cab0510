// Hand-made NIfTI files whose expected voxel world positions were computed with nibabel 5.0.
#pragma once
#include <cmath>

#include "io_test_util.h"

namespace mf::test {

/// 5x4x3 int16, qform only (code 1), qfac = -1, 90 degrees about z, pixdim 2 3 4, value i + 10j + 100k.
inline void write_qform_qfac_fixture(const fs::path& path, std::size_t drop_bytes = 0) {
  NiftiHeader h;
  h.dim = {3, 5, 4, 3, 1, 1, 1, 1};
  h.pixdim = {-1, 2, 3, 4, 1, 1, 1, 1};
  h.datatype = 4;  // DT_INT16
  h.bitpix = 16;
  h.qform_code = 1;
  h.quatern[2] = static_cast<float>(std::sqrt(0.5));
  h.qoffset[0] = 10, h.qoffset[1] = -20, h.qoffset[2] = 30;
  std::vector<std::int16_t> data;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) data.push_back(static_cast<std::int16_t>(i + 10 * j + 100 * k));
  auto bytes = bytes_of(data);
  h.write(path, bytes.substr(0, bytes.size() - drop_bytes));
}

/// 4x3x2 uint8, a sheared, left-handed sform (code 2) that must win over the identity qform (code 1);
/// scl_slope 2, scl_inter -5; raw value (i + 2j + 3k) * 7.
inline void write_sform_slope_fixture(const fs::path& path) {
  NiftiHeader h;
  h.dim = {3, 4, 3, 2, 1, 1, 1, 1};
  h.pixdim = {1, 1, 1, 1, 1, 1, 1, 1};
  h.datatype = 2;  // DT_UINT8
  h.bitpix = 8;
  h.scl_slope = 2, h.scl_inter = -5;
  h.qform_code = 1;
  h.sform_code = 2;
  const float srow[3][4] = {{0, 0, -1.5f, 40}, {2, 0.1f, 0, -10}, {0, 2.5f, 0, 5}};
  std::memcpy(h.srow, srow, sizeof srow);
  std::vector<std::uint8_t> data;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) data.push_back(static_cast<std::uint8_t>((i + 2 * j + 3 * k) * 7));
  h.write(path, bytes_of(data));
}

/// 3x2x2 float32 in metres (xyzt_units 1): sform diag(0.001, 0.002, 0.003), offset (0.01, 0.02, 0.03).
inline void write_metre_fixture(const fs::path& path) {
  NiftiHeader h;
  h.dim = {3, 3, 2, 2, 1, 1, 1, 1};
  h.pixdim = {1, 0.001f, 0.002f, 0.003f, 1, 1, 1, 1};
  h.xyzt_units = 1;
  h.sform_code = 1;
  const float srow[3][4] = {{0.001f, 0, 0, 0.01f}, {0, 0.002f, 0, 0.02f}, {0, 0, 0.003f, 0.03f}};
  std::memcpy(h.srow, srow, sizeof srow);
  std::vector<float> data(12);
  for (int v = 0; v < 12; ++v) data[v] = 0.5f * v;
  h.write(path, bytes_of(data));
}

/// 2x2x2 float32 with 3 components (dim = 5 2 2 2 1 3, intent vector); component c of voxel v is
/// 100c + v (LPS in the file, as ITK writes).
inline void write_vector_fixture(const fs::path& path) {
  NiftiHeader h;
  h.dim = {5, 2, 2, 2, 1, 3, 1, 1};
  h.intent_code = 1007;
  h.qform_code = 1;
  std::vector<float> data;  // NIfTI stores each component as a whole volume after the previous one
  for (int c = 0; c < 3; ++c)
    for (int v = 0; v < 8; ++v) data.push_back(static_cast<float>(100 * c + v));
  h.write(path, bytes_of(data));
}

/// A header with the given dim array (float32 data of the right size), pixdim 1, qform identity.
inline void write_dim_fixture(const fs::path& path, std::array<std::int16_t, 8> dim) {
  NiftiHeader h;
  h.dim = dim;
  h.qform_code = 1;
  std::size_t n = 1;
  for (int i = 1; i <= dim[0]; ++i) n *= static_cast<std::size_t>(dim[i]);
  h.write(path, std::string(4 * n, '\0'));
}

/// 2x2x2 float32 with neither qform nor sform (codes 0), pixdim 2 3 4: NIfTI "method 1".
inline void write_method1_fixture(const fs::path& path) {
  NiftiHeader h;
  h.dim = {3, 2, 2, 2, 1, 1, 1, 1};
  h.pixdim = {1, 2, 3, 4, 1, 1, 1, 1};
  h.write(path, std::string(32, '\0'));
}

}  // namespace mf::test
