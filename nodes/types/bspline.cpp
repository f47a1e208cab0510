#include "nodes/types/bspline.h"

#include <Eigen/Dense>
#include <cmath>

#include "framework/context.h"

namespace mf {

IndexMap::IndexMap(const Grid& grid) : origin(grid.origin) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = grid.direction[3 * r + c] * grid.spacing[c];
  const Eigen::Matrix3d inv = m.inverse();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) inverse[3 * r + c] = inv(r, c);
}

BSplineField::BSplineField(const Grid& lattice)
    : lattice(lattice), coefficients(3 * static_cast<std::size_t>(lattice.voxel_count()), 0.0) {}

namespace {

// The 4 lattice indices and weights along one axis; an axis of one control point has a single tap
// (weight 1 at that layer: the field is constant across a 2D image's slice).
struct Taps {
  std::int64_t first = 0;
  int count = 4;
  std::array<double, 4> w{}, dw{};
};

Taps taps(double t, std::int64_t dim, bool derivative) {
  Taps a;
  if (dim == 1) {
    a.first = 0;
    a.count = 1;
    a.w = {1, 0, 0, 0};
    a.dw = {0, 0, 0, 0};
    return a;
  }
  const double f = std::floor(t);
  a.first = static_cast<std::int64_t>(f) - 1;
  a.w = bspline_weights(t - f);
  if (derivative) a.dw = bspline_derivative_weights(t - f);
  return a;
}

// Interior fast path (every tap inside the lattice, no axis of one control point): the sums factor per
// axis, so each lattice row of 4 control points is reduced along x once and then weighted along y and z.
// Most of a registration's samples take it; the general code below handles borders and 2D lattices.
bool interior(const std::array<double, 3>& t, const std::array<std::int64_t, 3>& d, std::array<std::int64_t, 3>& first,
              std::array<double, 3>& frac) {
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(t[a]);
    first[a] = static_cast<std::int64_t>(f) - 1;
    frac[a] = t[a] - f;
    if (d[a] < 4 || first[a] < 0 || first[a] + 3 >= d[a]) return false;
  }
  return true;
}

}  // namespace

std::array<double, 3> BSplineField::displacement(const IndexMap& map, const std::array<double, 3>& x) const {
  const auto t = map(x);
  const auto& d = lattice.dims;
  std::array<std::int64_t, 3> first;
  std::array<double, 3> frac;
  if (interior(t, d, first, frac)) {
    const auto wx = bspline_weights(frac[0]), wy = bspline_weights(frac[1]), wz = bspline_weights(frac[2]);
    const std::size_t sy = 3 * static_cast<std::size_t>(d[0]), sz = sy * static_cast<std::size_t>(d[1]);
    const double* base = &coefficients[3 * static_cast<std::size_t>(first[0] + d[0] * (first[1] + d[1] * first[2]))];
    double u0 = 0, u1 = 0, u2 = 0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) {
        const double* c = base + k * sz + j * sy;
        const double r0 = wx[0] * c[0] + wx[1] * c[3] + wx[2] * c[6] + wx[3] * c[9];
        const double r1 = wx[0] * c[1] + wx[1] * c[4] + wx[2] * c[7] + wx[3] * c[10];
        const double r2 = wx[0] * c[2] + wx[1] * c[5] + wx[2] * c[8] + wx[3] * c[11];
        const double w = wy[j] * wz[k];
        u0 += w * r0, u1 += w * r1, u2 += w * r2;
      }
    return {u0, u1, u2};
  }
  const Taps a = taps(t[0], d[0], false), b = taps(t[1], d[1], false), c = taps(t[2], d[2], false);
  std::array<double, 3> u{0, 0, 0};
  for (int k = 0; k < c.count; ++k) {
    const std::int64_t kk = c.first + k;
    if (kk < 0 || kk >= d[2]) continue;
    for (int j = 0; j < b.count; ++j) {
      const std::int64_t jj = b.first + j;
      if (jj < 0 || jj >= d[1]) continue;
      const double wjk = b.w[j] * c.w[k];
      const double* row = &coefficients[3 * static_cast<std::size_t>(d[0] * (jj + d[1] * kk))];
      for (int i = 0; i < a.count; ++i) {
        const std::int64_t ii = a.first + i;
        if (ii < 0 || ii >= d[0]) continue;
        const double w = a.w[i] * wjk;
        const double* cp = row + 3 * ii;
        u[0] += w * cp[0];
        u[1] += w * cp[1];
        u[2] += w * cp[2];
      }
    }
  }
  return u;
}

std::array<double, 3> BSplineField::displacement_and_gradient(const IndexMap& map, const std::array<double, 3>& x,
                                                              std::array<double, 9>& gradient) const {
  const auto t = map(x);
  const auto& d = lattice.dims;
  std::array<double, 3> u{0, 0, 0};
  double du_dt[3][3] = {};  // du_r / dt_axis
  std::array<std::int64_t, 3> first;
  std::array<double, 3> frac;
  if (interior(t, d, first, frac)) {
    const auto wx = bspline_weights(frac[0]), wy = bspline_weights(frac[1]), wz = bspline_weights(frac[2]);
    const auto dx = bspline_derivative_weights(frac[0]), dy = bspline_derivative_weights(frac[1]),
               dz = bspline_derivative_weights(frac[2]);
    const std::size_t sy = 3 * static_cast<std::size_t>(d[0]), sz = sy * static_cast<std::size_t>(d[1]);
    const double* base = &coefficients[3 * static_cast<std::size_t>(first[0] + d[0] * (first[1] + d[1] * first[2]))];
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) {
        const double* c = base + k * sz + j * sy;
        const double w = wy[j] * wz[k], wdy = dy[j] * wz[k], wdz = wy[j] * dz[k];
        for (int r = 0; r < 3; ++r) {
          const double s = wx[0] * c[r] + wx[1] * c[3 + r] + wx[2] * c[6 + r] + wx[3] * c[9 + r];
          const double ds = dx[0] * c[r] + dx[1] * c[3 + r] + dx[2] * c[6 + r] + dx[3] * c[9 + r];
          u[r] += w * s;
          du_dt[r][0] += w * ds;
          du_dt[r][1] += wdy * s;
          du_dt[r][2] += wdz * s;
        }
      }
  } else {
    const Taps a = taps(t[0], d[0], true), b = taps(t[1], d[1], true), c = taps(t[2], d[2], true);
    for (int k = 0; k < c.count; ++k) {
      const std::int64_t kk = c.first + k;
      if (kk < 0 || kk >= d[2]) continue;
      for (int j = 0; j < b.count; ++j) {
        const std::int64_t jj = b.first + j;
        if (jj < 0 || jj >= d[1]) continue;
        for (int i = 0; i < a.count; ++i) {
          const std::int64_t ii = a.first + i;
          if (ii < 0 || ii >= d[0]) continue;
          const double* cp = &coefficients[3 * static_cast<std::size_t>(ii + d[0] * (jj + d[1] * kk))];
          const double w = a.w[i] * b.w[j] * c.w[k];
          const double wt[3] = {a.dw[i] * b.w[j] * c.w[k], a.w[i] * b.dw[j] * c.w[k], a.w[i] * b.w[j] * c.dw[k]};
          for (int r = 0; r < 3; ++r) {
            u[r] += w * cp[r];
            for (int ax = 0; ax < 3; ++ax) du_dt[r][ax] += wt[ax] * cp[r];
          }
        }
      }
    }
  }
  // Chain rule: dt_axis/dx_c is the index map's inverse matrix.
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) {
      double s = 0;
      for (int ax = 0; ax < 3; ++ax) s += du_dt[r][ax] * map.inverse[3 * ax + col];
      gradient[3 * r + col] = s;
    }
  return u;
}

namespace {

// One axis of a grid seen from one axis of a lattice with the same orientation: for every grid index the
// 4 lattice indices and weights, a tap beyond the lattice pointing at layer 0 with weight 0.
struct AxisTaps {
  std::vector<std::array<std::int64_t, 4>> index;
  std::vector<std::array<double, 4>> weight;
};

AxisTaps axis_taps(const IndexMap& map, const Grid& grid, int axis, std::int64_t lattice_dim) {
  const auto [t0, dt] = map.along_axis(grid, axis);
  AxisTaps out;
  const auto n = static_cast<std::size_t>(grid.dims[axis]);
  out.index.resize(n);
  out.weight.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Taps t = taps(t0 + dt * static_cast<double>(i), lattice_dim, false);
    for (int m = 0; m < 4; ++m) {
      const std::int64_t l = t.first + m;
      const bool inside = m < t.count && l >= 0 && l < lattice_dim;
      out.index[i][m] = inside ? l : 0;
      out.weight[i][m] = inside ? t.w[m] : 0.0;
    }
  }
  return out;
}

}  // namespace

std::vector<float> BSplineField::on_grid(const Grid& grid) const {
  const IndexMap map(lattice);
  const std::int64_t g0 = grid.dims[0], g1 = grid.dims[1], g2 = grid.dims[2];
  std::vector<float> out(3 * static_cast<std::size_t>(grid.voxel_count()));
  if (!grid.same_orientation(lattice)) {
    parallel_for(0, g1 * g2, 4, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t row = lo; row < hi; ++row)
        for (std::int64_t i = 0; i < g0; ++i) {
          const auto u = displacement(map, grid.to_world({double(i), double(row % g1), double(row / g1)}));
          for (int a = 0; a < 3; ++a) out[3 * static_cast<std::size_t>(i + g0 * row) + a] = static_cast<float>(u[a]);
        }
    });
    return out;
  }
  const std::int64_t l0 = lattice.dims[0], l1 = lattice.dims[1], l2 = lattice.dims[2];
  const AxisTaps tx = axis_taps(map, grid, 0, l0), ty = axis_taps(map, grid, 1, l1), tz = axis_taps(map, grid, 2, l2);
  // z pass: lattice (x, y) x grid z; then y: lattice x x grid (y, z); then x into `out`.
  std::vector<double> along_z(3 * static_cast<std::size_t>(l0 * l1 * g2)), along_y(3 * static_cast<std::size_t>(l0 * g1 * g2));
  parallel_for(0, g2, 1, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t k = lo; k < hi; ++k)
      for (std::int64_t v = 0; v < l0 * l1; ++v)
        for (int a = 0; a < 3; ++a) {
          double s = 0;
          for (int m = 0; m < 4; ++m) s += tz.weight[k][m] * coefficients[3 * static_cast<std::size_t>(v + l0 * l1 * tz.index[k][m]) + a];
          along_z[3 * static_cast<std::size_t>(v + l0 * l1 * k) + a] = s;
        }
  });
  parallel_for(0, g1 * g2, 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t j = row % g1, k = row / g1;
      for (std::int64_t i = 0; i < l0; ++i)
        for (int a = 0; a < 3; ++a) {
          double s = 0;
          for (int m = 0; m < 4; ++m) s += ty.weight[j][m] * along_z[3 * static_cast<std::size_t>(i + l0 * (ty.index[j][m] + l1 * k)) + a];
          along_y[3 * static_cast<std::size_t>(i + l0 * row) + a] = s;
        }
    }
  });
  parallel_for(0, g1 * g2, 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const double* in = &along_y[3 * static_cast<std::size_t>(l0 * row)];
      float* o = &out[3 * static_cast<std::size_t>(g0 * row)];
      for (std::int64_t i = 0; i < g0; ++i)
        for (int a = 0; a < 3; ++a) {
          double s = 0;
          for (int m = 0; m < 4; ++m) s += tx.weight[i][m] * in[3 * tx.index[i][m] + a];
          o[3 * i + a] = static_cast<float>(s);
        }
    }
  });
  return out;
}

Grid covering_lattice(const Grid& image, double spacing_mm) {
  Grid g;
  g.direction = image.direction;
  std::array<double, 3> first_index{};
  for (int a = 0; a < 3; ++a) {
    if (image.dims[a] == 1) {
      g.dims[a] = 1;
      g.spacing[a] = image.spacing[a];
      first_index[a] = 0;
      continue;
    }
    const double extent = image.spacing[a] * static_cast<double>(image.dims[a] - 1);
    const auto intervals = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent / spacing_mm - 1e-9)));
    g.spacing[a] = extent / static_cast<double>(intervals);
    g.dims[a] = intervals + 3;  // one control point beyond each face, cubic support
    first_index[a] = -g.spacing[a] / image.spacing[a];
  }
  g.origin = image.to_world(first_index);
  return g;
}

}  // namespace mf
