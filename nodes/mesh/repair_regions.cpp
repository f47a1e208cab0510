#include "nodes/mesh/repair_regions.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace mf::nodes::mesh {

namespace {

// Faces in VTK node order (the normal's sign does not matter here: only n n^T is used).
constexpr int kHexFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
constexpr int kWedgeFaces[5][4] = {{0, 1, 2, -1}, {3, 4, 5, -1}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
constexpr int kTetFaces[4][4] = {{0, 1, 2, -1}, {0, 1, 3, -1}, {1, 2, 3, -1}, {0, 2, 3, -1}};
// Directions whose normal-covariance eigenvalue reaches this fraction of the largest are constrained.
constexpr double kConstrainedFraction = 0.2;

std::span<const int[4]> faces_of(CellType type) {
  switch (type) {
    case CellType::Hexahedron: return kHexFaces;
    case CellType::Wedge: return kWedgeFaces;
    case CellType::Tetra: return kTetFaces;
    default: return {};
  }
}

std::span<const std::int64_t> cell_nodes(const Mesh& m, std::int64_t c) {
  return {m.connectivity.data() + m.offsets[c], m.connectivity.data() + m.offsets[c + 1]};
}

bool contains(std::span<const std::int64_t> nodes, std::int64_t n) {
  return std::find(nodes.begin(), nodes.end(), n) != nodes.end();
}

std::int64_t find_root(std::vector<std::int64_t>& parent, std::int64_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

NodeCells::NodeCells(const Mesh& mesh) : offsets(mesh.points.size() + 1, 0) {
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (is_solid(mesh.cell_types[c]))
      for (auto n : cell_nodes(mesh, static_cast<std::int64_t>(c))) ++offsets[n + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  cells.resize(offsets.back());
  auto fill = offsets;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (is_solid(mesh.cell_types[c]))
      for (auto n : cell_nodes(mesh, static_cast<std::int64_t>(c))) cells[fill[n]++] = static_cast<std::int64_t>(c);
}

std::vector<std::vector<std::int64_t>> connected_elements(const Mesh& mesh, const NodeCells& around,
                                                          std::vector<std::int64_t> bad) {
  std::sort(bad.begin(), bad.end());
  bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  // union-find over positions in `bad`: two bad elements sharing a node join
  std::vector<std::int64_t> parent(bad.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto index = [&](std::int64_t c) -> std::int64_t {
    auto it = std::lower_bound(bad.begin(), bad.end(), c);
    return it != bad.end() && *it == c ? it - bad.begin() : -1;
  };
  for (std::size_t i = 0; i < bad.size(); ++i)
    for (auto n : cell_nodes(mesh, bad[i]))
      for (auto c : around.of(n))
        if (auto j = index(c); j >= 0) {
          const auto a = find_root(parent, static_cast<std::int64_t>(i)), b = find_root(parent, j);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the smallest member
        }
  std::vector<std::vector<std::int64_t>> regions;
  std::vector<std::int64_t> region_of(bad.size(), -1);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto root = find_root(parent, static_cast<std::int64_t>(i));
    if (region_of[root] < 0) {
      region_of[root] = static_cast<std::int64_t>(regions.size());
      regions.emplace_back();
    }
    regions[region_of[root]].push_back(bad[i]);
  }
  return regions;
}

Projector surface_projector(const Mesh& mesh, const NodeCells& around, std::int64_t node) {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int faces = 0;
  const auto cells = around.of(node);
  for (auto c : cells) {
    const auto nodes = cell_nodes(mesh, c);
    for (const auto& face : faces_of(mesh.cell_types[c])) {
      const int corners = face[3] < 0 ? 3 : 4;
      std::array<std::int64_t, 4> f{};
      for (int i = 0; i < corners; ++i) f[i] = nodes[face[i]];
      if (!contains({f.data(), static_cast<std::size_t>(corners)}, node)) continue;
      // a boundary face belongs to no other volume element (any that had it would be around `node`)
      const bool shared = std::any_of(cells.begin(), cells.end(), [&](std::int64_t other) {
        if (other == c) return false;
        const auto o = cell_nodes(mesh, other);
        return std::all_of(f.begin(), f.begin() + corners, [&](std::int64_t n) { return contains(o, n); });
      });
      if (shared) continue;
      const auto p = [&](int i) { return Eigen::Vector3d(mesh.points[f[i]].data()); };
      const Eigen::Vector3d normal =
          corners == 3 ? (p(1) - p(0)).cross(p(2) - p(0)) : (p(2) - p(0)).cross(p(3) - p(1));
      if (normal.norm() == 0) continue;
      const Eigen::Vector3d unit = normal.normalized();
      covariance += unit * unit.transpose();
      ++faces;
    }
  }
  if (faces == 0) return kFixed;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  const double largest = eigen.eigenvalues()[2];
  Eigen::Matrix3d allowed = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i)
    if (eigen.eigenvalues()[i] < kConstrainedFraction * largest)
      allowed += eigen.eigenvectors().col(i) * eigen.eigenvectors().col(i).transpose();
  Projector out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = allowed(r, c);
  return out;
}

std::vector<std::int64_t> neighbour_ring(const Mesh& mesh, const NodeCells& around,
                                         const std::vector<std::int64_t>& nodes) {
  std::vector<std::int64_t> sorted = nodes, ring;
  std::sort(sorted.begin(), sorted.end());
  for (auto n : nodes)
    for (auto c : around.of(n))
      for (auto m : cell_nodes(mesh, c))
        if (!std::binary_search(sorted.begin(), sorted.end(), m)) ring.push_back(m);
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  return ring;
}

RegionProblem region_problem(const Mesh& mesh, const NodeCells& around, const std::vector<std::int64_t>& movable,
                             const std::vector<Projector>& projectors, std::vector<std::int64_t>& cells,
                             std::vector<std::int64_t>& local) {
  cells.clear();
  for (auto n : movable) cells.insert(cells.end(), around.of(n).begin(), around.of(n).end());
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());

  RegionProblem p;
  std::unordered_map<std::int64_t, std::int32_t> id;
  local = movable;
  for (std::size_t i = 0; i < movable.size(); ++i) id.emplace(movable[i], static_cast<std::int32_t>(i));
  for (auto c : cells)
    for (auto n : cell_nodes(mesh, c))
      if (id.emplace(n, static_cast<std::int32_t>(local.size())).second) local.push_back(n);
  p.movable = movable.size();
  p.projector = projectors;
  p.x.reserve(local.size());
  for (auto n : local) p.x.push_back(mesh.points[n]);
  std::vector<std::int32_t> element;
  for (auto c : cells) {
    element.clear();
    for (auto n : cell_nodes(mesh, c)) element.push_back(id.at(n));
    p.add_element(mesh.cell_types[c], element);
  }
  return p;
}

}  // namespace mf::nodes::mesh
