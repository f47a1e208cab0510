// Generated shapes for the mesh tests: a hexahedral block and triangulated spheres and boxes.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>

#include "nodes/types/mesh.h"

namespace mf::test {

using Point = std::array<double, 3>;

/// n^3 hexahedra of edge h centred on the origin (VTK node order), node set "boundary" = its surface nodes.
inline Mesh hex_block(int n, double h) {
  Mesh m;
  auto id = [n](int i, int j, int k) { return static_cast<std::int64_t>(i + (n + 1) * (j + (n + 1) * k)); };
  const double c = 0.5 * n * h;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        m.points.push_back({i * h - c, j * h - c, k * h - c});
        if (i == 0 || j == 0 || k == 0 || i == n || j == n || k == n) m.node_sets["boundary"].push_back(id(i, j, k));
      }
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.add_cell(CellType::Hexahedron, {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                                          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return m;
}

/// A UV sphere of radius r about `centre`, outward-facing triangles.
inline Surface sphere(double r, const Point& centre, int rings = 24, int segments = 48) {
  Surface s;
  const double pi = std::acos(-1.0);
  s.points.push_back({centre[0], centre[1], centre[2] - r});
  for (int i = 1; i < rings; ++i) {
    const double theta = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * pi * j / segments;
      s.points.push_back({centre[0] + r * std::sin(theta) * std::cos(phi), centre[1] + r * std::sin(theta) * std::sin(phi),
                          centre[2] - r * std::cos(theta)});
    }
  }
  s.points.push_back({centre[0], centre[1], centre[2] + r});
  const auto top = static_cast<std::int64_t>(s.points.size() - 1);
  auto ring = [&](int i, int j) { return static_cast<std::int64_t>(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      s.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  for (int j = 0; j < segments; ++j) s.triangles.push_back({top, ring(rings - 1, j), ring(rings - 1, j + 1)});
  return s;
}

/// The surface of the box [-half, half]^3, each face split into n x n squares of two triangles, every vertex
/// then moved by `map`.
inline Surface box_surface(double half, int n, const std::function<Point(const Point&)>& map) {
  Surface s;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto first = static_cast<std::int64_t>(s.points.size());
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Point x;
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
