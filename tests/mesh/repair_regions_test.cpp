// Tests of nodes/mesh/repair_regions: node-element adjacency, connected groups of bad elements, rings,
// the surface motions of flat, crease and corner boundary nodes, and the region problem.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/mesh/repair_regions.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

// A row of n unit hexahedra along x; node (i, j, k) is i + (n + 1) (j + 2 k).
Mesh row(int n) {
  Mesh m;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= n; ++i) m.points.push_back({double(i), double(j), double(k)});
  const auto id = [&](int i, int j, int k) -> std::int64_t { return i + (n + 1) * (j + 2 * k); };
  for (int i = 0; i < n; ++i)
    m.add_cell(CellType::Hexahedron, {id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0), id(i, 0, 1),
                                      id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)});
  return m;
}

// A 2 x 2 x 1 block of unit hexahedra; node (i, j, k) is i + 3 (j + 3 k).
Mesh slab() {
  Mesh m;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 2; ++i) m.points.push_back({double(i), double(j), double(k)});
  const auto id = [](int i, int j, int k) -> std::int64_t { return i + 3 * (j + 3 * k); };
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      m.add_cell(CellType::Hexahedron, {id(i, j, 0), id(i + 1, j, 0), id(i + 1, j + 1, 0), id(i, j + 1, 0),
                                        id(i, j, 1), id(i + 1, j, 1), id(i + 1, j + 1, 1), id(i, j + 1, 1)});
  return m;
}

// P applied to v.
std::array<double, 3> apply(const Projector& p, std::array<double, 3> v) {
  return {p[0] * v[0] + p[1] * v[1] + p[2] * v[2], p[3] * v[0] + p[4] * v[1] + p[5] * v[2],
          p[6] * v[0] + p[7] * v[1] + p[8] * v[2]};
}

}  // namespace

TEST_CASE("bad elements sharing a node form one region, others their own, ordered by first element", "[mesh][repair]") {
  const auto m = row(8);
  const NodeCells around(m);
  CHECK(around.of(1).size() == 2);  // node (1, 0, 0) is in elements 0 and 1
  CHECK(around.of(0).size() == 1);
  const auto regions = connected_elements(m, around, {6, 1, 0, 4, 5, 1});
  REQUIRE(regions.size() == 2);
  CHECK(regions[0] == std::vector<std::int64_t>{0, 1});
  CHECK(regions[1] == std::vector<std::int64_t>{4, 5, 6});
  CHECK(connected_elements(m, around, {}).empty());
}

TEST_CASE("a ring holds the nodes of the elements around a node set, without the set", "[mesh][repair]") {
  const auto m = row(4);
  const NodeCells around(m);
  // node (2, 0, 0) = 2: elements 1 and 2 have the nodes with i in 1..3
  const auto ring = neighbour_ring(m, around, {2});
  CHECK(ring == std::vector<std::int64_t>{1, 3, 6, 7, 8, 11, 12, 13, 16, 17, 18});
}

TEST_CASE("a boundary node slides in its face's plane, along a crease line, or not at all at a corner", "[mesh][repair]") {
  const auto m = slab();
  const NodeCells around(m);
  const auto id = [](int i, int j, int k) -> std::int64_t { return i + 3 * (j + 3 * k); };
  // the middle of the top face: its four top faces are z = 1, so it moves in x and y only
  const auto flat = surface_projector(m, around, id(1, 1, 1));
  const auto a = apply(flat, {0.3, -0.2, 0.7});
  CHECK(a[0] == Approx(0.3));
  CHECK(a[1] == Approx(-0.2));
  CHECK(a[2] == Approx(0).margin(1e-12));
  // the middle of the edge y = 0, z = 1: faces z = 1 and y = 0 meet at 90 degrees: only x is free
  const auto crease = surface_projector(m, around, id(1, 0, 1));
  const auto b = apply(crease, {0.3, -0.2, 0.7});
  CHECK(b[0] == Approx(0.3));
  CHECK(b[1] == Approx(0).margin(1e-12));
  CHECK(b[2] == Approx(0).margin(1e-12));
  // a corner of the slab: three orthogonal faces, no motion
  const auto corner = surface_projector(m, around, id(0, 0, 0));
  for (double v : corner) CHECK(v == Approx(0).margin(1e-12));
}

TEST_CASE("the region problem lists the movable nodes first and every element around them", "[mesh][repair]") {
  const auto m = row(4);
  const NodeCells around(m);
  std::vector<std::int64_t> cells, local;
  const auto p = region_problem(m, around, {2, 7}, {kFree, kFree}, cells, local);
  CHECK(cells == std::vector<std::int64_t>{1, 2});
  CHECK(p.movable == 2);
  REQUIRE(local.size() == 12);
  CHECK(local[0] == 2);
  CHECK(local[1] == 7);
  CHECK(p.types.size() == 2);
  for (std::size_t i = 0; i < local.size(); ++i) CHECK(p.x[i] == m.points[local[i]]);
  CHECK(p.scale == std::vector<double>{1.0, 1.0});  // unit cubes: mean edge 1
}
