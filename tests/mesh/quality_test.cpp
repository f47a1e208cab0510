// Tests of nodes/mesh/quality: per-element measures on hand-built hexahedra, wedges and tetrahedra, the
// JR table, q and epsilon against an atlas, and the messages for mismatched or surface meshes.
#include <catch2/catch.hpp>

#include <cmath>

#include "framework/error.h"
#include "nodes/mesh/quality.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

using Point = std::array<double, 3>;

// A unit-cube hexahedron at x offset `dx` whose two y = 1 top nodes (6, 7) are raised to z = h: corner
// Jacobians are 1 at the four y = 0 corners and h at the four y = 1 corners (worked by hand from the
// edge vectors), so JR = min(1, h) / max(1, h); the scaled Jacobian is 1 / sqrt(1 + (h - 1)^2) at the
// corners whose vertical edge is slanted.
void add_tapered_hex(Mesh& m, double dx, double h) {
  const auto first = static_cast<std::int64_t>(m.points.size());
  const std::vector<Point> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, h}, {0, 1, h}};
  for (auto x : p) m.points.push_back({x[0] + dx, x[1], x[2]});
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 8; ++i) ids.push_back(first + i);
  m.add_cell(CellType::Hexahedron, ids);
}

Mesh single(CellType type, const std::vector<Point>& points, const std::vector<std::int64_t>& order) {
  Mesh m;
  m.points = points;
  m.add_cell(type, order);
  return m;
}

const DataArray& cell_array(const Mesh& m, const std::string& name) {
  for (const auto& a : m.cell_data)
    if (a.name == name) return a;
  FAIL("no cell array " << name);
  throw;
}

QualityOut measure(const Mesh& m, const Mesh* atlas = nullptr) {
  return quality_run({std::make_shared<Mesh>(m), atlas ? std::make_shared<Mesh>(*atlas) : nullptr}, {}, null_context());
}

std::vector<std::string> percents(const Table& t) {
  std::vector<std::string> out;
  for (const auto& row : t.cells) out.push_back(row[2]);
  return out;
}

std::string error_of(const Mesh& m, const Mesh* atlas) {
  try {
    measure(m, atlas);
  } catch (const Error& e) {
    return std::string(e.what()) + "\nhelp: " + e.help();
  }
  return "no error";
}

const std::vector<Point> kWedge = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}};  // VTK positive
const std::vector<Point> kTet = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

}  // namespace

TEST_CASE("a unit cube hexahedron has JR 1, scaled jacobian 1 and is valid", "[mesh][quality]") {
  Mesh m;
  add_tapered_hex(m, 0, 1.0);
  const auto out = measure(m);
  CHECK(cell_array(*out.mesh, "min_det").values == std::vector<double>{1.0});
  CHECK(cell_array(*out.mesh, "jacobian_ratio").values == std::vector<double>{1.0});
  CHECK(cell_array(*out.mesh, "scaled_jacobian").values[0] == Approx(1.0));
  CHECK(cell_array(*out.mesh, "invalid").values == std::vector<double>{0.0});
  CHECK(percents(*out.jr_table) == std::vector<std::string>{"0", "0", "0", "0", "0", "100"});
  CHECK(out.stats->get("hexahedra").value() == 1);
  CHECK(out.stats->get("invalid").value() == 0);
  CHECK(out.stats->get("jr_min").value() == 1);
}

TEST_CASE("a tapered hexahedron has the Jacobian ratio and scaled jacobian worked out by hand", "[mesh][quality]") {
  for (double h : {2.0, 0.5, 4.0}) {
    INFO("h = " << h);
    Mesh m;
    add_tapered_hex(m, 0, h);
    const auto out = measure(m);
    CHECK(cell_array(*out.mesh, "jacobian_ratio").values[0] == Approx(std::min(1.0, h) / std::max(1.0, h)));
    CHECK(cell_array(*out.mesh, "min_det").values[0] == Approx(std::min(1.0, h)));
    CHECK(cell_array(*out.mesh, "scaled_jacobian").values[0] == Approx(1 / std::sqrt(1 + (h - 1) * (h - 1))));
  }
}

TEST_CASE("a hexahedron with a corner pushed through its opposite face is invalid", "[mesh][quality]") {
  Mesh m;
  add_tapered_hex(m, 0, 1.0);
  m.points[6] = {0.2, 0.2, 0.2};
  const auto out = measure(m);
  CHECK(cell_array(*out.mesh, "invalid").values == std::vector<double>{1.0});
  CHECK(cell_array(*out.mesh, "min_det").values[0] < 0);
  CHECK(out.stats->get("invalid").value() == 1);
  CHECK(out.stats->get("poor").value() == 1);
  CHECK(percents(*out.jr_table)[0] == "100");
}

TEST_CASE("wedges in both orientations: VTK's positive order is valid, the mirrored order is inverted", "[mesh][quality]") {
  const auto good = measure(single(CellType::Wedge, kWedge, {0, 1, 2, 3, 4, 5}));
  CHECK(cell_array(*good.mesh, "jacobian_ratio").values[0] == Approx(1.0));
  CHECK(cell_array(*good.mesh, "invalid").values[0] == 0);
  CHECK(cell_array(*good.mesh, "scaled_jacobian").values[0] == Approx(std::sqrt(0.5) * 2 / std::sqrt(3.0)));
  CHECK(good.stats->get("wedges").value() == 1);
  // (0,2,1)(3,5,4): each triangle's normal now points towards the other triangle
  const auto bad = measure(single(CellType::Wedge, kWedge, {0, 2, 1, 3, 5, 4}));
  CHECK(cell_array(*bad.mesh, "invalid").values[0] == 1);
  CHECK(cell_array(*bad.mesh, "jacobian_ratio").values[0] == Approx(-1.0));
  CHECK(bad.stats->get("invalid").value() == 1);
  // Node 4 raised to z = 4: corners 1 and 4 have Jacobian 4, the others 1 (by hand), JR = 0.25.
  auto tall = kWedge;
  tall[4] = {0, 1, 4};
  const auto tapered = measure(single(CellType::Wedge, tall, {0, 1, 2, 3, 4, 5}));
  CHECK(cell_array(*tapered.mesh, "jacobian_ratio").values[0] == Approx(0.25));
  CHECK(percents(*tapered.jr_table) == std::vector<std::string>{"0", "0", "100", "0", "0", "0"});
}

TEST_CASE("a tetrahedron has JR 1 unless inverted, and an inverted one is invalid", "[mesh][quality]") {
  const auto good = measure(single(CellType::Tetra, kTet, {0, 1, 2, 3}));
  CHECK(cell_array(*good.mesh, "jacobian_ratio").values[0] == 1.0);
  CHECK(cell_array(*good.mesh, "min_det").values[0] == Approx(1.0));
  // the corner with the two sqrt(2) edges: sqrt(2) * 1 / (1 * sqrt(2) * sqrt(2)) (1 for the regular tet)
  CHECK(cell_array(*good.mesh, "scaled_jacobian").values[0] == Approx(std::sqrt(0.5)));
  const auto bad = measure(single(CellType::Tetra, kTet, {0, 2, 1, 3}));
  CHECK(cell_array(*bad.mesh, "invalid").values[0] == 1);
  CHECK(cell_array(*bad.mesh, "min_det").values[0] == Approx(-1.0));
  CHECK(bad.stats->get("tetrahedra").value() == 1);
  CHECK(bad.stats->get("invalid").value() == 1);
}

TEST_CASE("the JR table counts elements into the thesis's six bins, lower edges inclusive", "[mesh][quality]") {
  CHECK(jr_bin(-1) == 0);
  CHECK(jr_bin(0.0299) == 0);
  CHECK(jr_bin(0.03) == 1);
  CHECK(jr_bin(0.2) == 2);
  CHECK(jr_bin(0.5999) == 3);
  CHECK(jr_bin(0.8) == 5);
  CHECK(jr_bin(1.0) == 5);
  Mesh m;
  // JR = 1/h: 0.01, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1, 1 -> bins 0, 1, 2, 2, 3, 4, 5, 5, 5 (plus one inverted)
  double dx = 0;
  for (double h : {100.0, 10.0, 5.0, 1 / 0.3, 2.0, 1 / 0.7, 1 / 0.9, 1.0, 1.0}) add_tapered_hex(m, dx += 2, h);
  add_tapered_hex(m, dx += 2, 1.0);
  m.points[m.points.size() - 2] = {dx + 0.2, 0.2, 0.2};  // node 6 of the last hexahedron through its base
  const auto out = measure(m);
  REQUIRE(out.jr_table->columns == std::vector<std::string>{"jr", "elements", "percent"});
  REQUIRE(out.jr_table->cells.size() == 6);
  CHECK(out.jr_table->cells[0][0] == "< 0.03");
  CHECK(out.jr_table->cells[5][0] == "0.8 - 1.0");
  std::vector<std::string> counts;
  for (const auto& row : out.jr_table->cells) counts.push_back(row[1]);
  CHECK(counts == std::vector<std::string>{"2", "1", "2", "1", "1", "3"});
  CHECK(percents(*out.jr_table) == std::vector<std::string>{"20", "10", "20", "10", "10", "30"});
  CHECK(out.stats->get("elements").value() == 10);
  CHECK(out.stats->get("poor").value() == 2);
  CHECK(out.stats->get("invalid").value() == 1);
}

TEST_CASE("with the atlas, q is JRmin over the atlas's JRmin and epsilon is 1 - mean q", "[mesh][quality]") {
  Mesh atlas, patient;
  add_tapered_hex(atlas, 0, 1.0);
  add_tapered_hex(atlas, 2, 2.0);  // atlas JR 0.5
  add_tapered_hex(patient, 0, 2.0);  // JR 0.5: q = 0.5
  add_tapered_hex(patient, 2, 4.0);  // JR 0.25: q = 0.5
  add_tapered_hex(atlas, 4, 1.0);
  add_tapered_hex(patient, 4, 1.0);  // q = 1
  const auto out = measure(patient, &atlas);
  const auto& q = cell_array(*out.mesh, "q").values;
  REQUIRE(q.size() == 3);
  CHECK(q[0] == Approx(0.5));
  CHECK(q[1] == Approx(0.5));
  CHECK(q[2] == Approx(1.0));
  CHECK(out.stats->get("epsilon").value() == Approx(1 - 2.0 / 3));
  CHECK(out.stats->get("q_min").value() == Approx(0.5));
  // the same mesh as its own atlas: no degradation
  CHECK(measure(atlas, &atlas).stats->get("epsilon").value() == Approx(0.0).margin(1e-15));
  // without the atlas there is no q
  CHECK_FALSE(measure(patient).stats->get("epsilon"));
}

TEST_CASE("an atlas with other nodes or elements is refused with what differs", "[mesh][quality]") {
  Mesh mesh, fewer, other;
  add_tapered_hex(mesh, 0, 1.0);
  add_tapered_hex(mesh, 2, 1.0);
  add_tapered_hex(fewer, 0, 1.0);
  CHECK(error_of(mesh, &fewer) ==
        "the atlas mesh does not match the mesh: nodes 16 in the mesh, 8 in the atlas\n"
        "help: give the atlas mesh this mesh was warped from (mesh.warp keeps nodes and elements in order)");
  other = mesh;
  std::swap(other.connectivity[8], other.connectivity[9]);
  CHECK(error_of(mesh, &other).find("the atlas mesh does not match the mesh: element 1 (0-based) has other nodes") == 0);
}

TEST_CASE("surface cells are skipped (NaN cell data), a surface-only mesh is refused, arrays are replaced", "[mesh][quality]") {
  Mesh m;
  add_tapered_hex(m, 0, 2.0);
  m.add_cell(CellType::Quad, {0, 1, 2, 3});
  m.cell_data.push_back({"jacobian_ratio", 1, {7.0, 7.0}});  // a stale array of an earlier run
  const auto out = measure(m);
  CHECK(out.stats->get("elements").value() == 1);
  const auto& jr = cell_array(*out.mesh, "jacobian_ratio").values;
  CHECK(jr[0] == Approx(0.5));
  CHECK(std::isnan(jr[1]));
  CHECK(out.mesh->cell_data.size() == 4);
  CHECK_NOTHROW(out.mesh->validate());
  Mesh surface;
  surface.points = kTet;
  surface.add_cell(CellType::Triangle, {0, 1, 2});
  CHECK(error_of(surface, nullptr) ==
        "the mesh has no volume elements (hexahedra, wedges or tetrahedra), so no Jacobian to measure\n"
        "help: mesh.quality measures FE volume meshes; a surface mesh has no corner Jacobians");
}
