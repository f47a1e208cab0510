#include "nodes/types/field_jacobian.h"

#include <algorithm>

#include "framework/context.h"
#include "nodes/types/bspline.h"  // IndexMap

namespace mf {

std::vector<float> field_determinants(const Field& u) {
  const Grid& g = u.grid;
  const IndexMap map(g);  // d index / d world, to turn index differences into world derivatives
  const std::int64_t dims[3] = {g.dims[0], g.dims[1], g.dims[2]};
  const std::int64_t stride[3] = {3, 3 * dims[0], 3 * dims[0] * dims[1]};
  std::vector<float> det(static_cast<std::size_t>(g.voxel_count()));
  parallel_for(0, dims[1] * dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t idx_jk[2] = {row % dims[1], row / dims[1]};
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const std::int64_t idx[3] = {i, idx_jk[0], idx_jk[1]};
        const float* at = &u.data[3 * static_cast<std::size_t>(i + dims[0] * row)];
        double du_dt[3][3];  // du_c / d index_a
        for (int a = 0; a < 3; ++a) {
          const std::int64_t below = idx[a] > 0 ? 1 : 0, above = idx[a] + 1 < dims[a] ? 1 : 0;
          const float* minus = at - below * stride[a];
          const float* plus = at + above * stride[a];
          const double span = static_cast<double>(below + above);
          for (int c = 0; c < 3; ++c) du_dt[c][a] = span > 0 ? (plus[c] - minus[c]) / span : 0.0;
        }
        double jac[9];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            double s = 0;
            for (int a = 0; a < 3; ++a) s += du_dt[r][a] * map.inverse[3 * a + c];
            jac[3 * r + c] = (r == c ? 1.0 : 0.0) + s;
          }
        det[static_cast<std::size_t>(i + dims[0] * row)] = static_cast<float>(
            jac[0] * (jac[4] * jac[8] - jac[5] * jac[7]) - jac[1] * (jac[3] * jac[8] - jac[5] * jac[6]) +
            jac[2] * (jac[3] * jac[7] - jac[4] * jac[6]));
      }
    }
  });
  return det;
}

}  // namespace mf
