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

// Where the voxels of one axis of `fine` fall on the same axis of `coarse` (same orientation): the lower
// neighbour's index and the fraction towards the upper one, clamped to the coarse grid.
struct AxisCells {
  std::vector<std::int64_t> base;
  std::vector<float> frac;
};

AxisCells axis_cells(const IndexMap& to_coarse, const Grid& fine, std::int64_t coarse_dim, int axis) {
  const auto [t0, dt] = to_coarse.along_axis(fine, axis);
  AxisCells c;
  c.base.resize(static_cast<std::size_t>(fine.dims[axis]));
  c.frac.resize(c.base.size());
  for (std::size_t i = 0; i < c.base.size(); ++i) {
    const double t = std::clamp(t0 + dt * static_cast<double>(i), 0.0, static_cast<double>(coarse_dim - 1));
    c.base[i] = std::min<std::int64_t>(static_cast<std::int64_t>(t), std::max<std::int64_t>(0, coarse_dim - 2));
    c.frac[i] = coarse_dim == 1 ? 0.0f : static_cast<float>(t - static_cast<double>(c.base[i]));
  }
  return c;
}

}  // namespace

std::vector<float> upsample(const Grid& coarse, const std::vector<float>& data, int components, const Grid& fine) {
  if (!coarse.same_orientation(fine))
    throw Error("upsample: the coarse grid is not oriented as the fine one", "this is a bug: take the coarse grid from sampling_grid");
  std::vector<float> out(static_cast<std::size_t>(fine.voxel_count()) * components);
  const IndexMap to_coarse(coarse);
  const AxisCells cx = axis_cells(to_coarse, fine, coarse.dims[0], 0), cy = axis_cells(to_coarse, fine, coarse.dims[1], 1),
                  cz = axis_cells(to_coarse, fine, coarse.dims[2], 2);
  // Offsets of the upper neighbour along each axis (0 on an axis of one voxel, where its weight is 0).
  const std::int64_t sx = coarse.dims[0] > 1 ? 1 : 0, sy = coarse.dims[1] > 1 ? coarse.dims[0] : 0,
                     sz = coarse.dims[2] > 1 ? coarse.dims[0] * coarse.dims[1] : 0;
  const std::int64_t nx = fine.dims[0], ny = fine.dims[1];
  parallel_for(0, fine.dims[1] * fine.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t j = row % ny, k = row / ny;
      const float fy = cy.frac[j], fz = cz.frac[k];
      const std::int64_t yz = cy.base[j] * coarse.dims[0] + cz.base[k] * coarse.dims[0] * coarse.dims[1];
      float* o = &out[static_cast<std::size_t>(nx * row) * components];
      for (std::int64_t i = 0; i < nx; ++i, o += components) {
        const float fx = cx.frac[i];
        const std::int64_t v = cx.base[i] + yz;
        for (int c = 0; c < components; ++c) {
          auto at = [&](std::int64_t w) { return data[static_cast<std::size_t>(w) * components + c]; };
          const float x00 = at(v) + fx * (at(v + sx) - at(v)), x10 = at(v + sy) + fx * (at(v + sy + sx) - at(v + sy));
          const float x01 = at(v + sz) + fx * (at(v + sz + sx) - at(v + sz)),
                      x11 = at(v + sz + sy) + fx * (at(v + sz + sy + sx) - at(v + sz + sy));
          const float y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
          o[c] = y0 + fz * (y1 - y0);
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
