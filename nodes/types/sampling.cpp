#include "nodes/types/sampling.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "framework/error.h"
#include "nodes/types/bspline.h"

namespace mf {

Grid sampling_grid(const Grid& reference, double spacing_mm) {
  Grid g = reference;
  for (int a = 0; a < 3; ++a) {
    if (reference.dims[a] == 1 || reference.spacing[a] >= spacing_mm) continue;
    const double extent = reference.spacing[a] * static_cast<double>(reference.dims[a] - 1);
    const auto intervals = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent / spacing_mm - 1e-9)));
    g.dims[a] = intervals + 1;
    g.spacing[a] = extent / static_cast<double>(intervals);
  }
  return g;
}

namespace {

// Where the voxels of one axis of `fine` fall on the same axis of `coarse` (same orientation): per fine
// voxel, the four coarse taps of Catmull-Rom interpolation and their weights. Beyond either end the
// samples continue linearly (c[-1] = 2 c[0] - c[1]), folded into the weights, so a field that is linear
// (an affine's) is reproduced exactly up to the ends.
struct AxisTaps {
  std::vector<std::array<std::int64_t, 4>> index;
  std::vector<std::array<float, 4>> weight;
};

AxisTaps axis_taps(const IndexMap& to_coarse, const Grid& fine, std::int64_t n, int axis) {
  const auto [t0, dt] = to_coarse.along_axis(fine, axis);
  AxisTaps a;
  const auto count = static_cast<std::size_t>(fine.dims[axis]);
  a.index.resize(count);
  a.weight.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    auto& idx = a.index[i];
    auto& w = a.weight[i];
    if (n == 1) {
      idx = {0, 0, 0, 0}, w = {1, 0, 0, 0};
      continue;
    }
    const double t = std::clamp(t0 + dt * static_cast<double>(i), 0.0, static_cast<double>(n - 1));
    const std::int64_t b = std::min<std::int64_t>(static_cast<std::int64_t>(t), n - 2);
    const double f = t - static_cast<double>(b), f2 = f * f, f3 = f2 * f;
    const double raw[4] = {(-f3 + 2 * f2 - f) / 2, (3 * f3 - 5 * f2 + 2) / 2, (-3 * f3 + 4 * f2 + f) / 2, (f3 - f2) / 2};
    double fold[4] = {raw[0], raw[1], raw[2], raw[3]};
    if (b == 0) fold[1] += 2 * raw[0], fold[2] -= raw[0], fold[0] = 0;              // c[-1] = 2 c[0] - c[1]
    if (b + 2 == n) fold[2] += 2 * raw[3], fold[1] -= raw[3], fold[3] = 0;          // c[n] = 2 c[n-1] - c[n-2]
    for (int k = 0; k < 4; ++k) {
      idx[k] = std::clamp<std::int64_t>(b - 1 + k, 0, n - 1);
      w[k] = static_cast<float>(fold[k]);
    }
  }
  return a;
}

// One separable pass: `in` (dims `d`, `components` per voxel) interpolated along `axis` onto `taps`.
std::vector<float> interpolate_axis(const std::vector<float>& in, std::array<std::int64_t, 3>& d, int components, int axis,
                                    const AxisTaps& taps) {
  std::array<std::int64_t, 3> out_dims = d;
  out_dims[axis] = static_cast<std::int64_t>(taps.index.size());
  std::vector<float> out(static_cast<std::size_t>(out_dims[0] * out_dims[1] * out_dims[2] * components));
  const std::int64_t c = components;
  // Strides (in floats) of the interpolated axis in `in`, and the rows of the output (every line of
  // voxels along x, whichever axis is interpolated).
  const std::int64_t stride = axis == 0 ? c : axis == 1 ? c * d[0] : c * d[0] * d[1];
  const std::int64_t nx = out_dims[0], ny = out_dims[1];
  parallel_for(0, out_dims[1] * out_dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t j = row % ny, k = row / ny;
      float* o = &out[static_cast<std::size_t>(nx * row * c)];
      if (axis == 0) {
        const float* src = &in[static_cast<std::size_t>(c * d[0] * (j + d[1] * k))];
        for (std::int64_t i = 0; i < nx; ++i) {
          const auto& idx = taps.index[i];
          const auto& w = taps.weight[i];
          for (std::int64_t q = 0; q < c; ++q)
            o[i * c + q] = w[0] * src[idx[0] * stride + q] + w[1] * src[idx[1] * stride + q] + w[2] * src[idx[2] * stride + q] +
                           w[3] * src[idx[3] * stride + q];
        }
        continue;
      }
      // Along y or z: four whole input rows, weighted (contiguous, so the loop vectorises).
      const std::int64_t at = axis == 1 ? j : k;
      const auto& idx = taps.index[at];
      const auto& w = taps.weight[at];
      const std::int64_t base = axis == 1 ? c * d[0] * d[1] * k : c * d[0] * j;
      const float* r0 = &in[static_cast<std::size_t>(base + idx[0] * stride)];
      const float* r1 = &in[static_cast<std::size_t>(base + idx[1] * stride)];
      const float* r2 = &in[static_cast<std::size_t>(base + idx[2] * stride)];
      const float* r3 = &in[static_cast<std::size_t>(base + idx[3] * stride)];
      for (std::int64_t x = 0; x < nx * c; ++x) o[x] = w[0] * r0[x] + w[1] * r1[x] + w[2] * r2[x] + w[3] * r3[x];
    }
  });
  d = out_dims;
  return out;
}

}  // namespace

std::vector<float> upsample(const Grid& coarse, const std::vector<float>& data, int components, const Grid& fine) {
  if (!coarse.same_orientation(fine))
    throw Error("upsample: the coarse grid is not oriented as the fine one", "this is a bug: take the coarse grid from sampling_grid");
  const IndexMap to_coarse(coarse);
  std::array<std::int64_t, 3> d = coarse.dims;
  // x, then y, then z: each pass enlarges one axis, so the first ones run on the smallest volumes.
  std::vector<float> v = interpolate_axis(data, d, components, 0, axis_taps(to_coarse, fine, coarse.dims[0], 0));
  v = interpolate_axis(v, d, components, 1, axis_taps(to_coarse, fine, coarse.dims[1], 1));
  return interpolate_axis(v, d, components, 2, axis_taps(to_coarse, fine, coarse.dims[2], 2));
}

Field sampled_field(const Transform& t, const Grid& grid, double spacing_mm) {
  const Grid coarse = sampling_grid(grid, spacing_mm);
  if (spacing_mm <= 0 || coarse.voxel_count() == grid.voxel_count()) return *t.to_field(grid);
  Field field;  // not Field(grid): its zeroed data would be replaced at once
  field.grid = grid;
  field.data = upsample(coarse, t.to_field(coarse)->data, 3, grid);
  return field;
}

}  // namespace mf
