#include "nodes/mesh/surface_locator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "framework/error.h"

namespace mf::nodes::mesh {

namespace {

Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point along(const Point& a, const Point& d, double t) { return {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]}; }
double distance2(const Point& a, const Point& b) {
  const Point d = sub(a, b);
  return dot(d, d);
}

// About this many cells at most: a query then touches few empty cells, and the grid stays small beside
// the surface itself.
constexpr double kMaxCells = 1 << 21;

}  // namespace

// Ericson's Voronoi-region walk: which vertex, edge or the face interior p projects onto.
Point closest_point_on_triangle(const Point& p, const Point& a, const Point& b, const Point& c) {
  const Point ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Point bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return along(a, ab, d1 / (d1 - d3));
  const Point cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return along(a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return along(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = va + vb + vc;
  if (!(denominator > 0)) return a;  // a degenerate (zero-area) triangle whose vertex regions did not catch p
  const double v = vb / denominator, w = vc / denominator;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}

SurfaceLocator::SurfaceLocator(const Surface& surface) : surface_(surface) {
  const auto& pts = surface.points;
  if (surface.triangles.empty())
    throw Error("the surface has no triangle", "check the surface's source, e.g. the isosurface threshold");
  const auto n = static_cast<std::int64_t>(pts.size());
  for (std::size_t t = 0; t < surface.triangles.size(); ++t)
    for (auto v : surface.triangles[t])
      if (v < 0 || v >= n)
        throw Error("the surface's triangle " + std::to_string(t) + " names vertex " + std::to_string(v) + " of " +
                        std::to_string(n),
                    "the surface is malformed: regenerate it");
  Point upper;
  lower_.fill(std::numeric_limits<double>::infinity());
  upper.fill(-std::numeric_limits<double>::infinity());
  double edges = 0;
  for (const auto& tri : surface.triangles) {
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 3; ++k) {
        lower_[k] = std::min(lower_[k], pts[tri[a]][k]);
        upper[k] = std::max(upper[k], pts[tri[a]][k]);
      }
      edges += std::sqrt(distance2(pts[tri[a]], pts[tri[(a + 1) % 3]]));
    }
  }
  // Cells about two mean edges wide hold a handful of triangles each.
  double h = std::max(2 * edges / (3.0 * static_cast<double>(surface.triangles.size())), 1e-6);
  auto count = [&](double size) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) cells *= std::floor((upper[k] - lower_[k]) / size) + 1;
    return cells;
  };
  while (count(h) > kMaxCells) h *= 1.25;
  for (int k = 0; k < 3; ++k) {
    dims_[k] = static_cast<std::int64_t>(std::floor((upper[k] - lower_[k]) / h)) + 1;
    cell_[k] = h;
  }

  // Each triangle goes into every cell its bounding box touches (two passes: counts, then ids).
  const std::int64_t cells = dims_[0] * dims_[1] * dims_[2];
  start_.assign(cells + 1, 0);
  auto for_cells = [&](const std::array<std::int64_t, 3>& tri, auto&& visit) {
    std::array<std::int64_t, 3> lo, hi;
    for (int k = 0; k < 3; ++k) {
      const double a = pts[tri[0]][k], b = pts[tri[1]][k], c = pts[tri[2]][k];
      lo[k] = cell_of(k, std::min({a, b, c}));
      hi[k] = cell_of(k, std::max({a, b, c}));
    }
    for (auto z = lo[2]; z <= hi[2]; ++z)
      for (auto y = lo[1]; y <= hi[1]; ++y)
        for (auto x = lo[0]; x <= hi[0]; ++x) visit(x + dims_[0] * (y + dims_[1] * z));
  };
  for (const auto& tri : surface.triangles) for_cells(tri, [&](std::int64_t c) { ++start_[c + 1]; });
  for (std::int64_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  triangles_.resize(static_cast<std::size_t>(start_[cells]));
  std::vector<std::int64_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t t = 0; t < surface.triangles.size(); ++t)
    for_cells(surface.triangles[t], [&](std::int64_t c) { triangles_[fill[c]++] = static_cast<std::int64_t>(t); });
}

std::int64_t SurfaceLocator::cell_of(int axis, double x) const {
  const double c = std::floor((x - lower_[axis]) / cell_[axis]);
  return static_cast<std::int64_t>(std::clamp(c, 0.0, static_cast<double>(dims_[axis] - 1)));
}

SurfaceLocator::Hit SurfaceLocator::closest(const Point& p) const {
  const std::array<std::int64_t, 3> c = {cell_of(0, p[0]), cell_of(1, p[1]), cell_of(2, p[2])};
  std::int64_t last_ring = 0;
  for (int k = 0; k < 3; ++k) last_ring = std::max({last_ring, c[k], dims_[k] - 1 - c[k]});
  const double h = std::min({cell_[0], cell_[1], cell_[2]});
  Hit best;
  double best2 = std::numeric_limits<double>::infinity();
  auto visit = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return;
    const std::int64_t cell = x + dims_[0] * (y + dims_[1] * z);
    for (auto i = start_[cell]; i < start_[cell + 1]; ++i) {
      const auto& tri = surface_.triangles[triangles_[i]];
      const Point q = closest_point_on_triangle(p, surface_.points[tri[0]], surface_.points[tri[1]], surface_.points[tri[2]]);
      const double d2 = distance2(p, q);
      if (d2 < best2) {
        best2 = d2;
        best.point = q;
        best.triangle = triangles_[i];
      }
    }
  };
  for (std::int64_t r = 0; r <= last_ring; ++r) {
    // The shell of cells at Chebyshev index distance r: any point in it is at least (r - 1) h from p.
    for (auto dz = -r; dz <= r; ++dz)
      for (auto dy = -r; dy <= r; ++dy) {
        if (std::abs(dz) == r || std::abs(dy) == r) {
          for (auto dx = -r; dx <= r; ++dx) visit(c[0] + dx, c[1] + dy, c[2] + dz);
        } else {
          visit(c[0] - r, c[1] + dy, c[2] + dz);
          if (r > 0) visit(c[0] + r, c[1] + dy, c[2] + dz);
        }
      }
    // The next shell is at least r h away.
    if (best.triangle >= 0 && best2 <= (r * h) * (r * h)) break;
  }
  best.distance = std::sqrt(best2);
  return best;
}

}  // namespace mf::nodes::mesh
