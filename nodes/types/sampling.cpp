#include "nodes/types/sampling.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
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

std::vector<float> upsample(const Grid& coarse, const std::vector<float>& data, int components, const Grid& fine) {
  std::vector<float> out(static_cast<std::size_t>(fine.voxel_count()) * components);
  const IndexMap to_coarse(coarse);
  const std::int64_t nx = fine.dims[0], ny = fine.dims[1];
  const std::int64_t cx = coarse.dims[0], cxy = coarse.dims[0] * coarse.dims[1];
  parallel_for(0, fine.dims[1] * fine.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      for (std::int64_t i = 0; i < nx; ++i) {
        const auto t = to_coarse(fine.to_world({static_cast<double>(i), j, k}));
        std::int64_t base[3];
        double f[3];
        for (int a = 0; a < 3; ++a) {
          const double c = std::clamp(t[a], 0.0, static_cast<double>(coarse.dims[a] - 1));
          base[a] = std::min<std::int64_t>(static_cast<std::int64_t>(c), std::max<std::int64_t>(0, coarse.dims[a] - 2));
          f[a] = coarse.dims[a] == 1 ? 0.0 : c - static_cast<double>(base[a]);
        }
        float* o = &out[static_cast<std::size_t>(i + nx * row) * components];
        for (int comp = 0; comp < components; ++comp) o[comp] = 0;
        for (int corner = 0; corner < 8; ++corner) {
          double w = 1;
          std::int64_t v = base[0] + cx * base[1] + cxy * base[2];
          for (int a = 0; a < 3; ++a) {
            const bool up = (corner >> a) & 1;
            if (up && coarse.dims[a] == 1) w = 0;
            w *= up ? f[a] : 1 - f[a];
            if (up && coarse.dims[a] > 1) v += a == 0 ? 1 : a == 1 ? cx : cxy;
          }
          if (w == 0) continue;
          const float* d = &data[static_cast<std::size_t>(v) * components];
          for (int comp = 0; comp < components; ++comp) o[comp] += static_cast<float>(w * d[comp]);
        }
      }
    }
  });
  return out;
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
