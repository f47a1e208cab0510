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

// Convolves every line along `axis` of `src` into `dst` (same size).
void blur_axis(const std::vector<float>& src, std::vector<float>& dst, const std::array<std::int64_t, 3>& dims,
               int axis, const std::vector<float>& k) {
  const std::int64_t n = dims[axis];
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? dims[0] : dims[0] * dims[1];
  const int radius = static_cast<int>(k.size() / 2);
  const std::int64_t a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;  // the two other axes
  const std::int64_t lines = dims[a1] * dims[a2];
  parallel_for(0, lines, 64, [&](std::int64_t lo, std::int64_t hi) {
    std::vector<float> line(static_cast<std::size_t>(n + 2 * radius));
    for (std::int64_t l = lo; l < hi; ++l) {
      std::array<std::int64_t, 3> ijk{0, 0, 0};
      ijk[a1] = l % dims[a1];
      ijk[a2] = l / dims[a1];
      const std::int64_t start = ijk[0] + dims[0] * (ijk[1] + dims[1] * ijk[2]);
      for (std::int64_t i = -radius; i < n + radius; ++i) {
        std::int64_t c = std::clamp<std::int64_t>(i, 0, n - 1);
        line[i + radius] = src[start + c * stride];
      }
      for (std::int64_t i = 0; i < n; ++i) {
        float acc = 0;
        const float* p = &line[i];
        for (std::size_t t = 0; t < k.size(); ++t) acc += k[t] * p[t];
        dst[start + i * stride] = acc;
      }
    }
  });
}

}  // namespace

Image gaussian_blur(const Image& in, const std::array<double, 3>& sigma_mm) {
  Image out = in;
  std::vector<float> tmp(in.data.size());
  for (int axis = 0; axis < 3; ++axis) {
    if (in.grid.dims[axis] < 2 || sigma_mm[axis] <= 0) continue;
    double sigma_vox = sigma_mm[axis] / in.grid.spacing[axis];
    if (sigma_vox < 1e-3) continue;
    blur_axis(out.data, tmp, in.grid.dims, axis, kernel(sigma_vox));
    out.data.swap(tmp);
  }
  return out;
}

}  // namespace mf
