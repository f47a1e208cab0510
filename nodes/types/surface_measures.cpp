#include "nodes/types/surface_measures.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mf {

namespace {

using P = std::array<double, 3>;

P cross(const P& a, const P& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
P sub(const P& a, const P& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

std::int64_t find_root(std::vector<std::int64_t>& parent, std::int64_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

double surface_area(const Surface& s) {
  double area = 0;
  for (const auto& t : s.triangles) {
    const P n = cross(sub(s.points[t[1]], s.points[t[0]]), sub(s.points[t[2]], s.points[t[0]]));
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return area;
}

double enclosed_volume(const Surface& s) {
  // Relative to the first point, so the sum does not lose digits far from the origin.
  if (s.points.empty()) return 0;
  const P o = s.points[0];
  double v = 0;
  for (const auto& t : s.triangles) {
    const P a = sub(s.points[t[0]], o), b = sub(s.points[t[1]], o), c = sub(s.points[t[2]], o);
    const P bc = cross(b, c);
    v += a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  }
  return v / 6;
}

std::int64_t open_edges(const Surface& s) {
  std::vector<std::pair<std::int64_t, std::int64_t>> edges;
  edges.reserve(3 * s.triangles.size());
  for (const auto& t : s.triangles)
    for (int e = 0; e < 3; ++e) edges.emplace_back(std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  std::int64_t open = 0;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    open += j - i != 2;
    i = j;
  }
  return open;
}

std::vector<std::int32_t> triangle_components(const Surface& s, std::int32_t& count) {
  std::vector<std::int64_t> parent(s.points.size());
  std::iota(parent.begin(), parent.end(), std::int64_t{0});
  for (const auto& t : s.triangles) {
    const auto a = find_root(parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const auto b = find_root(parent, t[k]);
      if (a != b) parent[b] = a;
    }
  }
  std::vector<std::int32_t> label(s.points.size(), -1), out(s.triangles.size());
  count = 0;
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const auto root = find_root(parent, s.triangles[i][0]);
    if (label[root] < 0) label[root] = count++;
    out[i] = label[root];
  }
  return out;
}

Surface keep_triangles(const Surface& s, const std::vector<std::int64_t>& triangles) {
  Surface out;
  std::vector<std::int64_t> renumber(s.points.size(), -1);
  out.triangles.reserve(triangles.size());
  for (const auto t : triangles) {
    std::array<std::int64_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      auto& r = renumber[s.triangles[t][k]];
      if (r < 0) {
        r = static_cast<std::int64_t>(out.points.size());
        out.points.push_back(s.points[s.triangles[t][k]]);
      }
      tri[k] = r;
    }
    out.triangles.push_back(tri);
  }
  return out;
}

}  // namespace mf
