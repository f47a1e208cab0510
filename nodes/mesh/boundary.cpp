#include "nodes/mesh/boundary.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "nodes/mesh/jacobian.h"

namespace mf::nodes::mesh {

namespace {

using Key = std::array<std::int64_t, 4>;  // the face's distinct nodes, sorted, padded with -1

// VTK's face lists (vtkTetra, vtkWedge, vtkHexahedron), local corner indices; -1 pads a triangle.
constexpr std::array<std::array<int, 4>, 4> kTetFaces{{{0, 1, 3, -1}, {1, 2, 3, -1}, {2, 0, 3, -1}, {0, 2, 1, -1}}};
constexpr std::array<std::array<int, 4>, 5> kWedgeFaces{
    {{0, 1, 2, -1}, {3, 5, 4, -1}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}}};
constexpr std::array<std::array<int, 4>, 6> kHexFaces{
    {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};

std::span<const std::array<int, 4>> faces_of(CellType type) {
  switch (type) {
    case CellType::Tetra: return kTetFaces;
    case CellType::Wedge: return kWedgeFaces;
    case CellType::Hexahedron: return kHexFaces;
    default: return {};
  }
}

struct Candidate {
  Key key;
  BoundaryFace face;
};

Key key_of(const BoundaryFace& f) {
  Key k{-1, -1, -1, -1};
  // insertion sort of at most 4 values
  for (int i = 0; i < f.count; ++i) {
    int j = i;
    for (; j > 0 && k[j - 1] > f.nodes[i]; --j) k[j] = k[j - 1];
    k[j] = f.nodes[i];
  }
  return k;
}

// Drops repeated nodes (a degenerate hexahedron's collapsed edge), keeping the cyclic order.
void drop_repeats(BoundaryFace& f) {
  int n = 0;
  std::array<std::int64_t, 4> kept{-1, -1, -1, -1};
  for (int i = 0; i < f.count; ++i)
    if (std::find(kept.begin(), kept.begin() + n, f.nodes[i]) == kept.begin() + n) kept[n++] = f.nodes[i];
  f.nodes = kept;
  f.count = n;
}

// Orients a face so that its Newell normal points away from its element's centroid (the VTK lists are
// outward for positive elements; this also holds for an inverted or oddly numbered one).
void orient_outward(BoundaryFace& f, const Mesh& m, const Point3& centroid) {
  Point3 n{0, 0, 0}, c{0, 0, 0};
  for (int i = 0; i < f.count; ++i) {
    const auto& a = m.points[f.nodes[i]];
    const auto& b = m.points[f.nodes[(i + 1) % f.count]];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    for (int d = 0; d < 3; ++d) c[d] += a[d] / f.count;
  }
  double dot = 0;
  for (int d = 0; d < 3; ++d) dot += n[d] * (c[d] - centroid[d]);
  if (dot < 0) std::reverse(f.nodes.begin(), f.nodes.begin() + f.count);
}

double distance(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

}  // namespace

std::vector<BoundaryFace> boundary_faces(const Mesh& m) {
  std::vector<Candidate> all;
  bool any_solid = false;
  for (std::size_t c = 0; c < m.cell_count(); ++c) {
    const auto faces = faces_of(m.cell_types[c]);
    if (faces.empty()) continue;
    any_solid = true;
    const std::int64_t* nodes = m.connectivity.data() + m.offsets[c];
    const std::int64_t corners = m.offsets[c + 1] - m.offsets[c];
    Point3 centroid{0, 0, 0};
    for (std::int64_t i = 0; i < corners; ++i)
      for (int d = 0; d < 3; ++d) centroid[d] += m.points[nodes[i]][d] / static_cast<double>(corners);
    for (const auto& local : faces) {
      BoundaryFace f;
      f.cell = static_cast<std::int64_t>(c);
      for (int i = 0; i < 4 && local[i] >= 0; ++i) f.nodes[f.count++] = nodes[local[i]];
      drop_repeats(f);
      if (f.count < 3) continue;
      orient_outward(f, m, centroid);
      all.push_back({key_of(f), f});
    }
  }
  std::vector<BoundaryFace> out;
  if (!any_solid) {
    for (std::size_t c = 0; c < m.cell_count(); ++c) {
      if (m.cell_types[c] != CellType::Triangle && m.cell_types[c] != CellType::Quad) continue;
      BoundaryFace f;
      f.cell = static_cast<std::int64_t>(c);
      for (std::int64_t i = m.offsets[c]; i < m.offsets[c + 1]; ++i) f.nodes[f.count++] = m.connectivity[i];
      out.push_back(f);
    }
    return out;
  }
  // A face shared by two elements appears twice with the same key: sort by key and keep the singles.
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.key < b.key; });
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i + 1;
    while (j < all.size() && all[j].key == all[i].key) ++j;
    if (j == i + 1) out.push_back(all[i].face);
    i = j;
  }
  std::sort(out.begin(), out.end(), [](const BoundaryFace& a, const BoundaryFace& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.nodes < b.nodes;
  });
  return out;
}

std::vector<std::int64_t> boundary_nodes(const Mesh& mesh) {
  std::vector<std::int64_t> nodes;
  for (const auto& f : boundary_faces(mesh)) nodes.insert(nodes.end(), f.nodes.begin(), f.nodes.begin() + f.count);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

BoundarySurface boundary_surface(const Mesh& mesh) {
  const auto faces = boundary_faces(mesh);
  BoundarySurface out;
  for (const auto& f : faces) out.mesh_nodes.insert(out.mesh_nodes.end(), f.nodes.begin(), f.nodes.begin() + f.count);
  std::sort(out.mesh_nodes.begin(), out.mesh_nodes.end());
  out.mesh_nodes.erase(std::unique(out.mesh_nodes.begin(), out.mesh_nodes.end()), out.mesh_nodes.end());
  const auto local = [&](std::int64_t node) {
    return static_cast<std::int64_t>(std::lower_bound(out.mesh_nodes.begin(), out.mesh_nodes.end(), node) -
                                     out.mesh_nodes.begin());
  };
  auto& s = out.surface;
  s.points.reserve(out.mesh_nodes.size());
  for (const auto n : out.mesh_nodes) s.points.push_back(mesh.points[n]);
  for (const auto& f : faces) {
    std::array<std::int64_t, 4> v{};
    for (int i = 0; i < f.count; ++i) v[i] = local(f.nodes[i]);
    if (f.count == 3) {
      s.triangles.push_back({v[0], v[1], v[2]});
    } else if (distance(s.points[v[0]], s.points[v[2]]) <= distance(s.points[v[1]], s.points[v[3]])) {
      s.triangles.push_back({v[0], v[1], v[2]});
      s.triangles.push_back({v[0], v[2], v[3]});
    } else {
      s.triangles.push_back({v[1], v[2], v[3]});
      s.triangles.push_back({v[1], v[3], v[0]});
    }
  }
  return out;
}

}  // namespace mf::nodes::mesh
