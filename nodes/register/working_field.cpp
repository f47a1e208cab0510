#include "nodes/register/working_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "framework/context.h"
#include "nodes/image/interpolate.h"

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
  const Grid& g = u.grid;
  const IndexMap map(g);  // d index / d world, to turn index differences into world derivatives
  std::atomic<std::int64_t> folded{0};
  std::mutex m;
  double min_det = 1e300;
  const std::int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  auto at = [&](std::int64_t i, std::int64_t j, std::int64_t k, int c) { return u.data[3 * static_cast<std::size_t>(g.index(i, j, k)) + c]; };
  parallel_for(0, ny * nz, 4, [&](std::int64_t lo, std::int64_t hi) {
    double local_min = 1e300;
    std::int64_t local_folded = 0;
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t j = row % ny, k = row / ny;
      for (std::int64_t i = 0; i < nx; ++i) {
        double du_dt[3][3];  // du_c / d index_a, zero along an axis of one voxel
        const std::int64_t idx[3] = {i, j, k}, dims[3] = {nx, ny, nz};
        for (int a = 0; a < 3; ++a) {
          std::int64_t lo_i[3] = {i, j, k}, hi_i[3] = {i, j, k};
          lo_i[a] = std::max<std::int64_t>(0, idx[a] - 1);
          hi_i[a] = std::min<std::int64_t>(dims[a] - 1, idx[a] + 1);
          const double span = static_cast<double>(hi_i[a] - lo_i[a]);
          for (int c = 0; c < 3; ++c)
            du_dt[c][a] = span > 0 ? (at(hi_i[0], hi_i[1], hi_i[2], c) - at(lo_i[0], lo_i[1], lo_i[2], c)) / span : 0.0;
        }
        double jac[9];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            double s = 0;
            for (int a = 0; a < 3; ++a) s += du_dt[r][a] * map.inverse[3 * a + c];
            jac[3 * r + c] = (r == c ? 1.0 : 0.0) + s;
          }
        const double det = jac[0] * (jac[4] * jac[8] - jac[5] * jac[7]) - jac[1] * (jac[3] * jac[8] - jac[5] * jac[6]) +
                           jac[2] * (jac[3] * jac[7] - jac[4] * jac[6]);
        local_min = std::min(local_min, det);
        local_folded += det <= 0;
      }
    }
    folded += local_folded;
    std::lock_guard<std::mutex> lock(m);
    min_det = std::min(min_det, local_min);
  });
  return {min_det, folded.load()};
}

}  // namespace mf::nodes::registration
