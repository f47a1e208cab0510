#include "nodes/mesh/scanline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "framework/context.h"
#include "framework/error.h"
#include "nodes/types/bspline.h"

namespace mf::nodes::mesh {

namespace {

constexpr int kFraction = 16;                 // fixed point: 1/65536 voxel
constexpr double kScale = 1 << kFraction;
constexpr double kLimitVox = 1099511627776.0;  // 2^40: |index| * 2^16 stays far inside int64
using Wide = __int128;

struct Fixed {
  std::int64_t y, z;
};

struct Projected {
  Fixed v[3];
  double x[3];   // index-space x of each vertex
  Wide area;     // twice the signed projected area, E_ab(c)
  std::int64_t jlo, jhi, klo, khi;
};

struct Crossing {
  std::int32_t j;
  double x;
  int sign;
  bool operator<(const Crossing& o) const { return j != o.j ? j < o.j : x < o.x; }
};

// E_ab(p) = (b - a) x (p - a), exact; antisymmetric in (a, b), so two triangles sharing an edge see the
// same value with opposite signs.
Wide edge(const Fixed& a, const Fixed& b, const Fixed& p) {
  return static_cast<Wide>(b.y - a.y) * (p.z - a.z) - static_cast<Wide>(b.z - a.z) * (p.y - a.y);
}

// The sign of E_ab at p + (e, e^2) for a vanishing e > 0: E's own sign, else those of its partial
// derivatives dE/dy = -(b.z - a.z) and dE/dz = b.y - a.y (Edelsbrunner & Muecke's simulation of
// simplicity). Never 0 for a != b.
int perturbed_sign(Wide e, const Fixed& a, const Fixed& b) {
  if (e != 0) return e > 0 ? 1 : -1;
  if (b.z != a.z) return b.z > a.z ? -1 : 1;
  return b.y > a.y ? 1 : -1;
}

// Whole voxels of a fixed-point coordinate, rounded down or up (>> is arithmetic in C++20).
std::int64_t floor_div(std::int64_t a) { return a >> kFraction; }
std::int64_t ceil_div(std::int64_t a) { return -((-a) >> kFraction); }

std::vector<Projected> project(const Surface& s, const Grid& grid) {
  const IndexMap map(grid);
  std::vector<std::array<double, 3>> q(s.points.size());
  std::vector<Fixed> f(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    q[i] = map(s.points[i]);
    for (const double c : q[i])
      if (!(std::abs(c) < kLimitVox))
        throw Error("surface point " + std::to_string(i) + " is " + (std::isfinite(c) ? "over 2^40 voxels from" : "not finite on") +
                        " the grid " + grid.describe(),
                    "check the surface's units (mm) and the reference image");
    f[i] = {std::llround(q[i][1] * kScale), std::llround(q[i][2] * kScale)};
  }
  std::vector<Projected> out;
  out.reserve(s.triangles.size());
  for (const auto& t : s.triangles) {
    Projected p;
    for (int k = 0; k < 3; ++k) p.v[k] = f[t[k]], p.x[k] = q[t[k]][0];
    p.area = edge(p.v[0], p.v[1], p.v[2]);
    if (p.area == 0) continue;  // seen edge-on: no row crosses its interior
    const auto [ylo, yhi] = std::minmax({p.v[0].y, p.v[1].y, p.v[2].y});
    const auto [zlo, zhi] = std::minmax({p.v[0].z, p.v[1].z, p.v[2].z});
    p.jlo = std::max<std::int64_t>(ceil_div(ylo), 0);
    p.jhi = std::min<std::int64_t>(floor_div(yhi), grid.dims[1] - 1);
    p.klo = std::max<std::int64_t>(ceil_div(zlo), 0);
    p.khi = std::min<std::int64_t>(floor_div(zhi), grid.dims[2] - 1);
    if (p.jlo <= p.jhi && p.klo <= p.khi) out.push_back(p);
  }
  return out;
}

// The crossings of row (j, k) with triangle t, if the (perturbed) row passes through its projection.
bool cross_row(const Projected& t, std::int64_t j, std::int64_t k, Crossing& c) {
  const Fixed p{j << kFraction, k << kFraction};
  const int s = t.area > 0 ? 1 : -1;
  const Wide e0 = edge(t.v[1], t.v[2], p), e1 = edge(t.v[2], t.v[0], p), e2 = edge(t.v[0], t.v[1], p);
  if (s * perturbed_sign(e0, t.v[1], t.v[2]) < 0 || s * perturbed_sign(e1, t.v[2], t.v[0]) < 0 ||
      s * perturbed_sign(e2, t.v[0], t.v[1]) < 0)
    return false;
  // Barycentric weights at the unperturbed row: lambda_a = E_bc(p) / E_ab(c) etc.
  const double area = static_cast<double>(t.area);
  c.j = static_cast<std::int32_t>(j);
  c.x = (static_cast<double>(e0) * t.x[0] + static_cast<double>(e1) * t.x[1] + static_cast<double>(e2) * t.x[2]) / area;
  c.sign = s;
  return true;
}

}  // namespace

std::vector<float> inside_mask(const Surface& surface, const Grid& grid, InsideRule rule) {
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  std::vector<float> mask(static_cast<std::size_t>(grid.voxel_count()), 0.0f);
  if (mask.empty()) return mask;
  const auto tris = project(surface, grid);

  // Triangles by slice k (compressed rows), so that slices are independent tasks.
  std::vector<std::int64_t> start(static_cast<std::size_t>(nz) + 1, 0);
  for (const auto& t : tris)
    for (auto k = t.klo; k <= t.khi; ++k) ++start[k + 1];
  for (std::int64_t k = 0; k < nz; ++k) start[k + 1] += start[k];
  std::vector<std::int32_t> by_slice(static_cast<std::size_t>(start[nz]));
  {
    auto fill = start;
    for (std::size_t i = 0; i < tris.size(); ++i)
      for (auto k = tris[i].klo; k <= tris[i].khi; ++k) by_slice[fill[k]++] = static_cast<std::int32_t>(i);
  }

  const bool parity = rule == InsideRule::Parity;
  parallel_for(0, nz, 1, [&](std::int64_t k0, std::int64_t k1) {
    std::vector<Crossing> row;
    for (std::int64_t k = k0; k < k1; ++k) {
      row.clear();
      for (auto at = start[k]; at < start[k + 1]; ++at) {
        const auto& t = tris[by_slice[at]];
        Crossing c;
        for (auto j = t.jlo; j <= t.jhi; ++j)
          if (cross_row(t, j, k, c)) row.push_back(c);
      }
      std::sort(row.begin(), row.end());
      float* slice = mask.data() + k * nx * ny;
      for (std::size_t a = 0; a < row.size();) {
        std::size_t b = a;
        while (b < row.size() && row[b].j == row[a].j) ++b;
        // Sweep the row: the crossings before voxel centre i decide it.
        float* line = slice + row[a].j * nx;
        int winding = 0;
        std::size_t next = a;
        for (std::int64_t i = 0; i < nx; ++i) {
          for (; next < b && row[next].x < static_cast<double>(i); ++next) winding += parity ? 1 : row[next].sign;
          const bool inside = parity ? (winding & 1) != 0 : winding != 0;
          if (inside) line[i] = 1.0f;
          else if (next == b) break;
        }
        a = b;
      }
    }
  });
  return mask;
}

}  // namespace mf::nodes::mesh
