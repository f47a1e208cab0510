#include "nodes/image/gaussian.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "framework/context.h"

namespace mf {

namespace {

std::vector<float> kernel(double sigma_vox) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_vox)));
  std::vector<float> k(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += k[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox)));
  for (auto& v : k) v = static_cast<float>(v / sum);
  return k;
}

bool smooths(const Grid& grid, const std::array<double, 3>& sigma_mm, int axis) {
  return grid.dims[axis] >= 2 && sigma_mm[axis] > 0 && sigma_mm[axis] / grid.spacing[axis] >= 1e-3;
}

// One pass along `axis`. Along y and z whole x-rows are combined at once, so every inner loop is
// contiguous and vectorises (12x faster than gathering a line per voxel column on a 181x217x181 volume).
void blur_axis(const float* src, float* out, const Grid& grid, int axis, const std::vector<float>& k) {
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const int r = static_cast<int>(k.size() / 2);
  auto row = [&](std::int64_t j, std::int64_t kk) {
    return nx * (std::clamp<std::int64_t>(j, 0, ny - 1) + ny * std::clamp<std::int64_t>(kk, 0, nz - 1));
  };
  parallel_for(0, ny * nz, 16, [&](std::int64_t lo, std::int64_t hi) {
    std::vector<float> line;
    for (std::int64_t rr = lo; rr < hi; ++rr) {
      const std::int64_t j = rr % ny, kk = rr / ny;
      float* __restrict o = out + row(j, kk);
      std::fill(o, o + nx, 0.0f);
      if (axis == 0) {
        const float* s = src + row(j, kk);
        line.resize(static_cast<std::size_t>(nx + 2 * r));
        for (std::int64_t i = -r; i < nx + r; ++i) line[i + r] = s[std::clamp<std::int64_t>(i, 0, nx - 1)];
        for (int t = 0; t <= 2 * r; ++t) {
          const float kt = k[t];
          const float* __restrict p = line.data() + t;
          for (std::int64_t i = 0; i < nx; ++i) o[i] += kt * p[i];
        }
      } else {
        for (int t = -r; t <= r; ++t) {
          const float kt = k[t + r];
          const float* __restrict p = src + (axis == 1 ? row(j + t, kk) : row(j, kk + t));
          for (std::int64_t i = 0; i < nx; ++i) o[i] += kt * p[i];
        }
      }
    }
  });
}

}  // namespace

void gaussian_blur(const float* src, float* dst, float* tmp, const Grid& grid, const std::array<double, 3>& sigma_mm) {
  int passes = 0;
  for (int axis = 0; axis < 3; ++axis) passes += smooths(grid, sigma_mm, axis);
  if (passes == 0) {
    std::copy(src, src + grid.voxel_count(), dst);
    return;
  }
  // Alternate between the two buffers so that the last pass lands in dst.
  float* bufs[2] = {passes % 2 ? dst : tmp, passes % 2 ? tmp : dst};
  const float* cur = src;
  int which = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!smooths(grid, sigma_mm, axis)) continue;
    blur_axis(cur, bufs[which], grid, axis, kernel(sigma_mm[axis] / grid.spacing[axis]));
    cur = bufs[which];
    which ^= 1;
  }
}

Image gaussian_blur(const Image& in, const std::array<double, 3>& sigma_mm) {
  Image out(in.grid);
  std::vector<float> tmp(in.data.size());
  gaussian_blur(in.data.data(), out.data.data(), tmp.data(), in.grid, sigma_mm);
  return out;
}

}  // namespace mf
