// Cubic B-spline free-form deformations (Rueckert 1999): the basis, and a control lattice evaluated exactly
// (C2) at world points. Used as one element of a Transform chain.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/types/grid.h"

namespace mf {

/// Uniform cubic B-spline weights at fraction u in [0, 1): w[m] multiplies control point floor(t) - 1 + m.
inline std::array<double, 4> bspline_weights(double u) {
  const double v = 1 - u, u2 = u * u, u3 = u2 * u;
  return {v * v * v / 6, (3 * u3 - 6 * u2 + 4) / 6, (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6};
}

/// d/du of bspline_weights.
inline std::array<double, 4> bspline_derivative_weights(double u) {
  const double v = 1 - u;
  return {-v * v / 2, (3 * u * u - 4 * u) / 2, (-3 * u * u + 2 * u + 1) / 2, u * u / 2};
}

/// A grid's world -> continuous-index map, inverted once (Grid::to_index inverts per call).
struct IndexMap {
  std::array<double, 9> inverse{};  ///< row-major (direction * diag(spacing))^-1
  std::array<double, 3> origin{};
  explicit IndexMap(const Grid& grid);
  std::array<double, 3> operator()(const std::array<double, 3>& x) const {
    const double d0 = x[0] - origin[0], d1 = x[1] - origin[1], d2 = x[2] - origin[2];
    return {inverse[0] * d0 + inverse[1] * d1 + inverse[2] * d2, inverse[3] * d0 + inverse[4] * d1 + inverse[5] * d2,
            inverse[6] * d0 + inverse[7] * d1 + inverse[8] * d2};
  }
  /// For a `grid` of the mapped grid's orientation: voxel i along `axis` has continuous index
  /// first + i * step on that axis here, whatever its other indices ({first, step}).
  std::array<double, 2> along_axis(const Grid& grid, int axis) const {
    std::array<double, 3> unit{0, 0, 0};
    unit[axis] = 1;
    const double first = (*this)(grid.to_world({0, 0, 0}))[axis];
    return {first, (*this)(grid.to_world(unit))[axis] - first};
  }
};

/// m x for a row-major 4x4 affine m (its last row 0 0 0 1) and a point x.
inline std::array<double, 3> affine_point(const std::array<double, 16>& m, const std::array<double, 3>& x) {
  return {m[0] * x[0] + m[1] * x[1] + m[2] * x[2] + m[3], m[4] * x[0] + m[5] * x[1] + m[6] * x[2] + m[7],
          m[8] * x[0] + m[9] * x[1] + m[10] * x[2] + m[11]};
}

/// The continuous index in `target` of P(x) + v, for x the voxel (i, j, k) of `grid` and P an affine map
/// (row-major 4x4; none: the identity): t = base(j, k) + i step + A v, A the target's world-to-index
/// matrix. One map per row, then 9 multiply-adds per voxel (the warps and compositions of whole grids,
/// instead of a world position and a full map at every voxel).
struct RowIndexMap {
  RowIndexMap(const Grid& grid, const IndexMap& target, const std::array<double, 16>* affine = nullptr)
      : grid(grid), target(target), affine(affine) {
    const auto o = map({0, 0, 0}), x1 = map({1, 0, 0});
    for (int a = 0; a < 3; ++a) step[a] = x1[a] - o[a];
  }
  std::array<double, 3> base(std::int64_t j, std::int64_t k) const {
    return map({0.0, static_cast<double>(j), static_cast<double>(k)});
  }
  std::array<double, 3> at(const std::array<double, 3>& row_base, std::int64_t i, const float* v) const {
    const auto& m = target.inverse;
    const double di = static_cast<double>(i);
    return {row_base[0] + di * step[0] + m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
            row_base[1] + di * step[1] + m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            row_base[2] + di * step[2] + m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
  }
  const Grid& grid;
  const IndexMap& target;
  const std::array<double, 16>* affine;
  std::array<double, 3> step{};

 private:
  std::array<double, 3> map(const std::array<double, 3>& ijk) const {
    const auto x = grid.to_world(ijk);
    return target(affine ? affine_point(*affine, x) : x);
  }
};

/// Index t strictly inside a cell of a grid of dims `d` whose axes are all longer than one voxel: the
/// cell's lower corner `b` and the fractions `f`. False at the last face, outside and on flat axes.
inline bool interior_cell(const std::array<double, 3>& t, const std::array<std::int64_t, 3>& d, std::int64_t b[3], double f[3]) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] < 2 || !(t[a] >= 0 && t[a] < static_cast<double>(d[a] - 1))) return false;
    b[a] = static_cast<std::int64_t>(t[a]);
    f[a] = t[a] - static_cast<double>(b[a]);
  }
  return true;
}

/// The displacement u(x) = sum_ijk B(t0 - i) B(t1 - j) B(t2 - k) c_ijk of a cubic B-spline on a control
/// lattice, t = the continuous lattice index of x. `lattice` gives the world position of every control
/// point (it usually extends one spacing beyond the image on each side, so the whole image is in full
/// support); coefficients are world-mm RAS displacements, 3 per control point, x fastest. Control points
/// beyond the lattice count as zero, so u fades to 0 within two spacings outside it.
struct BSplineField {
  Grid lattice;
  std::vector<double> coefficients;  ///< 3 * lattice.voxel_count()

  BSplineField() = default;
  /// Zero coefficients on `lattice`.
  explicit BSplineField(const Grid& lattice);

  /// u at world point x; `map` must be IndexMap(lattice).
  std::array<double, 3> displacement(const IndexMap& map, const std::array<double, 3>& x) const;
  /// u at x and its gradient du_r/dx_c (row-major 3x3, world mm / mm).
  std::array<double, 3> displacement_and_gradient(const IndexMap& map, const std::array<double, 3>& x,
                                                  std::array<double, 9>& gradient) const;
  /// u at every voxel of `grid`, 3 floats per voxel, x fastest: displacement() at each voxel centre, by
  /// three separable passes (z, y, x) when `grid` has the lattice's orientation (a few operations per voxel
  /// instead of 64 taps: composing an elementary FFD onto a working field), pointwise otherwise. Parallel.
  std::vector<float> on_grid(const Grid& grid) const;
};

/// The lattice that covers `image` with control points every `spacing_mm` (rounded so the lattice spans
/// the image exactly on each axis, at most spacing_mm apart) plus one control point beyond each face,
/// in the image's orientation. An axis of one voxel gets a single control layer (2D images).
Grid covering_lattice(const Grid& image, double spacing_mm);

}  // namespace mf
