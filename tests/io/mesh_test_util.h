// Helpers for the mesh format tests: reading and writing through the registry, comparing meshes,
// and checking that neighbouring elements are oriented alike.
#pragma once
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>

#include "framework/error.h"
#include "io_test_util.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/types/mesh.h"

namespace mf::test {

inline std::shared_ptr<const Mesh> read_mesh(const fs::path& path, const ReadOptions& options = {},
                                             const Context& ctx = null_context()) {
  const FileReader* reader = io_registry().reader_for("mesh", path);
  REQUIRE(reader);
  return std::dynamic_pointer_cast<const Mesh>(reader->read(path, options, ctx));
}

inline void write_mesh(const Mesh& mesh, const fs::path& path, const Context& ctx = null_context()) {
  const FileWriter* writer = io_registry().writer_for("mesh", path);
  REQUIRE(writer);
  writer->write(mesh, path, ctx);
}

/// The error message of reading `path` as a mesh, or "no error".
inline std::string mesh_error(const fs::path& path, const ReadOptions& options = {}) {
  try {
    read_mesh(path, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

/// Points (to a relative tolerance), cells and sets of two meshes agree.
inline void check_same_mesh(const Mesh& a, const Mesh& b, double tolerance = 1e-12) {
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    for (int k = 0; k < 3; ++k) REQUIRE(a.points[i][k] == Approx(b.points[i][k]).epsilon(tolerance).margin(1e-300));
  CHECK(a.cell_types == b.cell_types);
  CHECK(a.offsets == b.offsets);
  CHECK(a.connectivity == b.connectivity);
  CHECK(a.node_sets == b.node_sets);
  CHECK(a.element_sets == b.element_sets);
}

/// Counts pairs of solid elements that share a face with the same orientation (a consistently oriented
/// mesh has every shared face traversed in opposite directions by its two elements), using VTK 9.1's
/// outward face lists. `shared` receives the number of shared faces.
inline std::size_t orientation_conflicts(const Mesh& mesh, std::size_t& shared) {
  static const std::map<CellType, std::vector<std::vector<int>>> faces = {
      {CellType::Hexahedron, {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}},
      {CellType::Wedge, {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}}},
      {CellType::Tetra, {{0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 2, 1}}}};
  std::map<std::vector<std::int64_t>, std::vector<std::int64_t>> seen;  // sorted ids -> oriented cycle
  std::size_t conflicts = 0;
  shared = 0;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    auto it = faces.find(mesh.cell_types[c]);
    if (it == faces.end()) continue;
    for (const auto& f : it->second) {
      std::vector<std::int64_t> cycle;
      for (int local : f) cycle.push_back(mesh.connectivity[mesh.offsets[c] + local]);
      std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
      auto key = cycle;
      std::sort(key.begin(), key.end());
      auto [pos, inserted] = seen.emplace(key, cycle);
      if (inserted) continue;
      ++shared;
      if (pos->second == cycle) ++conflicts;  // same direction: one of the two is inverted
    }
  }
  return conflicts;
}

/// Counts per cell type.
inline std::map<CellType, std::size_t> type_counts(const Mesh& mesh) {
  std::map<CellType, std::size_t> out;
  for (auto t : mesh.cell_types) out[t]++;
  return out;
}

/// A small mesh with every solid type, non-trivial sets and data: a unit cube hexahedron, a wedge on
/// its top face and a tetrahedron beside it; all positively oriented in VTK order.
inline Mesh sample_mesh() {
  Mesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},
              {0.5, 0, 1.75}, {0.5, 1, 1.75}, {2, 0, 0}, {2, 0.5, 1.5}};
  m.add_cell(CellType::Hexahedron, {0, 1, 2, 3, 4, 5, 6, 7});
  // Wedge with triangles 4-5-8 (y = 0) and 7-6-9 (y = 1): (0,1,2)'s normal points away from (3,4,5).
  m.add_cell(CellType::Wedge, {4, 5, 8, 7, 6, 9});
  m.add_cell(CellType::Tetra, {1, 10, 2, 11});
  m.node_sets = {{"base", {0, 1, 2, 3}}, {"tip", {11}}};
  m.element_sets = {{"solid", {0, 2}}, {"roof", {1}}};
  return m;
}

}  // namespace mf::test
