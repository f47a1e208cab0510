#include "nodes/register/working_field.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "nodes/types/field_jacobian.h"
#include "nodes/types/transform.h"

namespace mf::nodes::registration {

void compose_elementary(Field& u, const BSplineField& e) {
  const Grid& g = u.grid;
  const Field& old = u;
  Field out(g);
  const IndexMap g_map(g);
  const RowIndexMap rows(g, g_map);
  const auto& dims = g.dims;
  const std::int64_t nx = dims[0], ny = dims[1];
  const std::size_t sy = 3 * static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
  // Slice by slice, e evaluated on the slice only: two fields in memory, not three (on a 1 mm grid over a
  // 0.8 mm head each is 170 MB).
  parallel_for(0, dims[2], 1, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t k = lo; k < hi; ++k) {
      Grid slice = g;
      slice.dims[2] = 1;
      slice.origin = g.to_world({0.0, 0.0, static_cast<double>(k)});
      const std::vector<float> e_on_slice = e.on_grid(slice);
      for (std::int64_t j = 0; j < ny; ++j) {
        const std::int64_t row = j + ny * k;
        const auto row_base = rows.base(j, k);
        for (std::int64_t i = 0; i < nx; ++i) {
          const float* d = &e_on_slice[3 * static_cast<std::size_t>(i + nx * j)];
          float* o = &out.data[3 * static_cast<std::size_t>(i + nx * row)];
          auto t = rows.at(row_base, i, d);
          for (int a = 0; a < 3; ++a) t[a] = std::clamp(t[a], 0.0, static_cast<double>(dims[a] - 1));
          std::int64_t b[3];
          double f[3];
          if (interior_cell(t, dims, b, f)) {  // u_old(x + d), trilinear
            const float* p = &old.data[3 * static_cast<std::size_t>(b[0] + nx * (b[1] + ny * b[2]))];
            for (int a = 0; a < 3; ++a) {
              const float* q = p + a;
              const double c00 = q[0] + f[0] * (q[3] - q[0]), c10 = q[sy] + f[0] * (q[sy + 3] - q[sy]);
              const double c01 = q[sz] + f[0] * (q[sz + 3] - q[sz]), c11 = q[sz + sy] + f[0] * (q[sz + sy + 3] - q[sz + sy]);
              const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
              o[a] = static_cast<float>(d[a] + (c0 + f[2] * (c1 - c0)));
            }
            continue;
          }
          // The grid's last face or a flat axis.
          const auto uo = sample_displacement(old, g_map, g.to_world(t));
          for (int a = 0; a < 3; ++a) o[a] = static_cast<float>(d[a] + uo[a]);
        }
      }
    }
  });
  u.data.swap(out.data);
}

FieldFolds field_folds(const Field& u) {
  const auto det = field_determinants(u);
  FieldFolds f;
  f.min_det = det.empty() ? 1.0 : *std::min_element(det.begin(), det.end());
  f.folded = std::count_if(det.begin(), det.end(), [](float d) { return d <= 0; });
  return f;
}

}  // namespace mf::nodes::registration
