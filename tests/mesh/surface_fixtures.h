// Generated surfaces, meshes and images for the mesh tests: icosphere, cube, subdivided mapped box, hex block,
// distance ball.
#pragma once
#include <cmath>
#include <functional>
#include <map>
#include <memory>

#include "nodes/types/image.h"
#include "nodes/types/mesh.h"

namespace mf::test {

using P3 = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

inline double dist(const P3& a, const P3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

/// An icosahedron subdivided `levels` times, vertices on the sphere, triangles outward.
inline Surface icosphere(const P3& c, double r, int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<P3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                       {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::int64_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  const auto unit = [](P3 x) {
    const double n = std::hypot(x[0], x[1], x[2]);
    return P3{x[0] / n, x[1] / n, x[2] / n};
  };
  for (auto& x : v) x = unit(x);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> mid;
    const auto midpoint = [&](std::int64_t a, std::int64_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(unit({v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2]}));
      return mid[key] = static_cast<std::int64_t>(v.size() - 1);
    };
    std::vector<std::array<std::int64_t, 3>> g;
    for (const auto& tri : f) {
      const auto a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), d = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, d});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], d, b});
      g.push_back({a, b, d});
    }
    f = std::move(g);
  }
  Surface s;
  for (const auto& x : v) s.points.push_back({c[0] + r * x[0], c[1] + r * x[1], c[2] + r * x[2]});
  s.triangles = f;
  return s;
}

/// The box [lo, hi] as 12 outward triangles.
inline Surface box(const P3& lo, const P3& hi) {
  Surface s;
  for (int k = 0; k < 8; ++k) s.points.push_back({k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]});
  // corner k has bit 0 = x, bit 1 = y, bit 2 = z; faces listed counter-clockwise seen from outside
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.triangles.push_back({q[0], q[1], q[2]});
    s.triangles.push_back({q[0], q[2], q[3]});
  }
  return s;
}

/// A block of n[0] x n[1] x n[2] unit hexahedra of edge h from `origin`, VTK node order, node (i, j, k) at
/// index i + (n0+1) (j + (n1+1) k). Cell data "material": 1 for cells with k < n[2] / 2, else 2.
inline std::shared_ptr<Mesh> hex_block(const std::array<int, 3>& n, double h, const P3& origin = {0, 0, 0}) {
  auto m = std::make_shared<Mesh>();
  const auto id = [&](int i, int j, int k) { return static_cast<std::int64_t>(i + (n[0] + 1) * (j + (n[1] + 1) * k)); };
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i) m->points.push_back({origin[0] + h * i, origin[1] + h * j, origin[2] + h * k});
  DataArray material{"material", 1, {}};
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        m->add_cell(CellType::Hexahedron, {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                                           id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
        material.values.push_back(k < n[2] / 2 ? 1.0 : 2.0);
      }
  m->cell_data.push_back(material);
  return m;
}

/// n^3 hexahedra of edge h centred on the origin, with node set "boundary" (its surface nodes).
inline Mesh centred_hex_block(int n, double h) {
  Mesh m = *hex_block({n, n, n}, h, {-0.5 * n * h, -0.5 * n * h, -0.5 * n * h});
  auto& boundary = m.node_sets["boundary"];
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        if (i == 0 || j == 0 || k == 0 || i == n || j == n || k == n)
          boundary.push_back(static_cast<std::int64_t>(i + (n + 1) * (j + (n + 1) * k)));
  return m;
}

/// r - |x - c| at the voxel centres of `grid`.
inline std::shared_ptr<Image> distance_ball(const Grid& grid, const P3& c, double r) {
  auto image = std::make_shared<Image>(grid);
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i)
        image->data[grid.index(i, j, k)] =
            static_cast<float>(r - dist(grid.to_world({double(i), double(j), double(k)}), c));
  return image;
}

/// The surface of the box [-half, half]^3, each face split into n x n squares of two triangles, every vertex
/// then moved by `map`.
inline Surface box_surface(double half, int n, const std::function<P3(const P3&)>& map) {
  Surface s;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto first = static_cast<std::int64_t>(s.points.size());
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          P3 x;
          x[axis] = side * half;
          x[u] = -half + 2 * half * i / n;
          x[v] = -half + 2 * half * j / n;
          s.points.push_back(map(x));
        }
      auto id = [&](int i, int j) { return first + i + (n + 1) * j; };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    }
  return s;
}

}  // namespace mf::test
