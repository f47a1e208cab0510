// Small generated images with known answers for the denoising tests.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "nodes/types/image.h"

namespace mf::test {

inline Grid grid_of(std::int64_t nx, std::int64_t ny, std::int64_t nz) {
  Grid g;
  g.dims = {nx, ny, nz};
  return g;
}

/// Background 0 with a disc (or ball) of `a`, a square (cube) of `b` inside it and a small one of `c`:
/// four piecewise-constant classes {0, a, b, c}; `classes` gets the true class index (0..3) per voxel.
inline Image class_phantom(std::int64_t n, bool three_d, float a, float b, float c, std::vector<int>* classes = nullptr) {
  const std::int64_t nz = three_d ? n : 1;
  Image img(grid_of(n, n, nz));
  if (classes) classes->assign(img.data.size(), 0);
  const double h = (n - 1) / 2.0;
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t i = 0; i < n; ++i) {
        const double x = (i - h) / h, y = (j - h) / h, z = three_d ? (k - h) / h : 0.0;
        // In 3D the shapes are larger so that every class keeps a few percent of the voxels.
        const double r = three_d ? 0.9 : 0.7, h2 = three_d ? 0.4 : 0.3, h3 = three_d ? 0.25 : 0.12;
        int cls = 0;
        if (x * x + y * y + z * z < r * r) cls = 1;
        if (std::abs(x + 0.15) < h2 && std::abs(y) < h2 && std::abs(z) < h2) cls = 2;
        if (std::abs(x - 0.35) < h3 && std::abs(y - 0.1) < h3 && std::abs(z) < h3) cls = 3;
        const float v[4] = {0.0f, a, b, c};
        const std::int64_t idx = img.grid.index(i, j, k);
        img.data[idx] = v[cls];
        if (classes) (*classes)[idx] = cls;
      }
  return img;
}

/// A vertical step edge: `lo` for x < n/2, `hi` from x = n/2 on.
inline Image step_image(std::int64_t n, float lo, float hi) {
  Image img(grid_of(n, n, 1));
  for (std::int64_t j = 0; j < n; ++j)
    for (std::int64_t i = 0; i < n; ++i) img.data[img.grid.index(i, j, 0)] = i < n / 2 ? lo : hi;
  return img;
}

inline double mse(const Image& a, const Image& b) {
  double s = 0;
  for (std::size_t v = 0; v < a.data.size(); ++v) s += (double(a.data[v]) - b.data[v]) * (double(a.data[v]) - b.data[v]);
  return s / static_cast<double>(a.data.size());
}

}  // namespace mf::test
