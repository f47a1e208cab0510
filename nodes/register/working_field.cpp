#include "nodes/register/working_field.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "nodes/image/interpolate.h"
#include "nodes/types/field_jacobian.h"

namespace mf::nodes::registration {

void compose_elementary(Field& u, const BSplineField& e, const Transform& exact) {
  const Grid& g = u.grid;
  const Field old = u;
  const std::vector<float> e_on_grid = e.on_grid(g);
  const IndexMap g_map(g);
  const TransformSampler exact_sampler(exact);
  const std::int64_t nx = g.dims[0], ny = g.dims[1];
  parallel_for(0, g.dims[1] * g.dims[2], 2, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      for (std::int64_t i = 0; i < nx; ++i) {
        const auto x = g.to_world({static_cast<double>(i), j, k});
        const float* d = &e_on_grid[3 * static_cast<std::size_t>(i + nx * row)];
        const std::array<double, 3> y{x[0] + d[0], x[1] + d[1], x[2] + d[2]};
        const auto t = g_map(y);
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside = inside && t[a] >= 0 && t[a] <= static_cast<double>(g.dims[a] - 1);
        float* out = &u.data[3 * static_cast<std::size_t>(i + nx * row)];
        if (inside) {
          const auto uo = sample_displacement(old, g_map, y);
          for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(d[a] + uo[a]);
        } else {
          const auto z = exact_sampler.apply(x);
          for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(z[a] - x[a]);
        }
      }
    }
  });
}

Image warp_by_field(const Image& moving, const Field& u, float outside) {
  const Grid& g = u.grid;
  Image out(g);
  const ImageSampler sampler(moving, Interpolation::Linear);
  const std::int64_t nx = g.dims[0], ny = g.dims[1];
  parallel_for(0, g.dims[1] * g.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::size_t v = static_cast<std::size_t>(i + nx * row);
        auto x = g.to_world({static_cast<double>(i), j, k});
        for (int a = 0; a < 3; ++a) x[a] += u.data[3 * v + a];
        out.data[v] = sampler.at_world(x, outside);
      }
    }
  });
  return out;
}

FieldFolds field_folds(const Field& u) {
  const auto det = field_determinants(u);
  FieldFolds f;
  f.min_det = det.empty() ? 1.0 : *std::min_element(det.begin(), det.end());
  f.folded = std::count_if(det.begin(), det.end(), [](float d) { return d <= 0; });
  return f;
}

}  // namespace mf::nodes::registration
