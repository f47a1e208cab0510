// Tests of nodes/mesh/repair (mesh.repair): hand-tangled hexahedron and wedge blocks are untangled without
// moving any node outside their regions, surface nodes slide or stay, an unfixable region is reported
// with the best state kept, and the messages.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "framework/error.h"
#include "framework/registry.h"
#include "nodes/io/convert.h"
#include "nodes/io/register_io.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/mesh/repair.h"
#include "nodes/mesh/repair_regions.h"
#include "nodes/types/register_types.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

// A block of nx x ny x nz unit hexahedra; node (i, j, k) is i + (nx + 1) (j + (ny + 1) k). With
// `wedges`, every hexahedron is split into two wedges along its (i, j) -> (i + 1, j + 1) diagonal.
Mesh block(int nx, int ny, int nz, bool wedges = false) {
  Mesh m;
  const auto id = [&](int i, int j, int k) -> std::int64_t { return i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.points.push_back({double(i), double(j), double(k)});
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::int64_t a = id(i, j, k), b = id(i + 1, j, k), c = id(i + 1, j + 1, k), d = id(i, j + 1, k);
        const std::int64_t up = id(0, 0, 1);
        if (!wedges) {
          m.add_cell(CellType::Hexahedron, {a, b, c, d, a + up, b + up, c + up, d + up});
        } else {
          // VTK's positive wedge: its bottom triangle clockwise seen from the top, like (0,0) (0,1) (1,0)
          m.add_cell(CellType::Wedge, {a, d, b, a + up, d + up, b + up});
          m.add_cell(CellType::Wedge, {c, b, d, c + up, b + up, d + up});
        }
      }
  return m;
}

std::int64_t node_at(int nx, int ny, int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); }

struct Measured {
  std::size_t invalid = 0, poor = 0;
  std::vector<std::int64_t> bad;
};
Measured measure(const Mesh& m) {
  Measured out;
  const auto q = mesh_quality(m);
  for (std::size_t c = 0; c < q.size(); ++c) {
    out.invalid += q[c].min_det <= 0;
    out.poor += q[c].jacobian_ratio < 0.03;
    if (q[c].min_det <= 0 || q[c].jacobian_ratio < 0.03) out.bad.push_back(static_cast<std::int64_t>(c));
  }
  return out;
}

// The nodes of `cells` and of `rings` rings of elements around them.
std::set<std::int64_t> reach(const Mesh& m, const std::vector<std::int64_t>& cells, int rings) {
  std::set<std::int64_t> nodes;
  for (auto c : cells) nodes.insert(m.connectivity.begin() + m.offsets[c], m.connectivity.begin() + m.offsets[c + 1]);
  for (int r = 0; r < rings; ++r) {
    auto grown = nodes;
    for (std::size_t c = 0; c < m.cell_count(); ++c) {
      const auto first = m.connectivity.begin() + m.offsets[c], last = m.connectivity.begin() + m.offsets[c + 1];
      if (std::any_of(first, last, [&](std::int64_t n) { return nodes.count(n) > 0; })) grown.insert(first, last);
    }
    nodes = grown;
  }
  return nodes;
}

RepairOut repair(const Mesh& m, RepairParams p = {}) { return repair_run({std::make_shared<Mesh>(m)}, p, null_context()); }

double stat(const RepairOut& out, const char* name) { return out.stats->get(name).value(); }

const DataArray& cell_array(const Mesh& m, const std::string& name) {
  for (const auto& a : m.cell_data)
    if (a.name == name) return a;
  FAIL("no cell array " << name);
  throw;
}

// The nodes on a boundary face (a face of one element only) of a hexahedron and wedge mesh.
std::vector<std::int64_t> boundary_nodes(const Mesh& m) {
  static const std::vector<std::vector<int>> kHex = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                     {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  static const std::vector<std::vector<int>> kWedgeFaces = {{0, 1, 2}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
  std::map<std::vector<std::int64_t>, int> count;
  for (std::size_t c = 0; c < m.cell_count(); ++c)
    for (const auto& f : m.cell_types[c] == CellType::Hexahedron ? kHex : kWedgeFaces) {
      std::vector<std::int64_t> key;
      for (int i : f) key.push_back(m.connectivity[m.offsets[c] + i]);
      std::sort(key.begin(), key.end());
      ++count[key];
    }
  std::set<std::int64_t> out;
  for (const auto& [key, n] : count)
    if (n == 1) out.insert(key.begin(), key.end());
  return {out.begin(), out.end()};
}

// x + sum_i v_i sin(w_i . x + phase_i): 8 plane waves of wavelength `wavelength_mm` in random
// directions with random amplitude vectors (rms `amplitude_mm` per wave and axis / sqrt 8), seeded.
void smooth_random_warp(Mesh& m, double amplitude_mm, double wavelength_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  struct Wave {
    std::array<double, 3> k, v;
    double phase;
  };
  std::vector<Wave> waves(8);
  for (auto& w : waves) {
    double length = 0;
    for (auto& c : w.k) c = normal(rng), length += c * c;
    for (auto& c : w.k) c *= 2 * std::numbers::pi / wavelength_mm / std::sqrt(length);
    for (auto& c : w.v) c = normal(rng) * amplitude_mm / std::sqrt(8.0);
    w.phase = phase(rng);
  }
  for (auto& x : m.points) {
    std::array<double, 3> u{};
    for (const auto& w : waves) {
      const double s = std::sin(w.k[0] * x[0] + w.k[1] * x[1] + w.k[2] * x[2] + w.phase);
      for (int a = 0; a < 3; ++a) u[a] += w.v[a] * s;
    }
    for (int a = 0; a < 3; ++a) x[a] += u[a];
  }
}

// Every node outside `allowed` is bit-identical in `after`.
void check_untouched(const Mesh& before, const Mesh& after, const std::set<std::int64_t>& allowed) {
  std::size_t same = 0;
  for (std::size_t n = 0; n < before.points.size(); ++n)
    if (!allowed.count(static_cast<std::int64_t>(n))) {
      CHECK(after.points[n] == before.points[n]);
      ++same;
    }
  CHECK(same > 0);
}

}  // namespace

TEST_CASE("repair untangles an interior node pushed through a face of a hex block and moves nothing else", "[mesh][repair]") {
  // 4^3 with the region limited to the bad elements' own nodes; 8^3 with the default two rings, so that
  // nodes beyond the rings exist
  for (auto [size, rings] : {std::pair{4, 0}, std::pair{8, 2}}) {
    auto m = block(size, size, size);
    const int mid = size / 2;
    m.points[node_at(size, size, mid, mid, mid)][2] += 1.6;  // through the top faces of its four upper elements
    const auto start = measure(m);
    REQUIRE(start.invalid == 4);
    RepairParams p;
    p.max_rings = rings;
    const auto out = repair(m, p);
    const auto end = measure(*out.mesh);
    CHECK(end.invalid == 0);
    CHECK(end.poor == 0);
    CHECK(stat(out, "invalid_before") == 4);
    CHECK(stat(out, "poor_before") == start.poor);
    CHECK(stat(out, "invalid_after") == 0);
    CHECK(stat(out, "poor_after") == 0);
    CHECK(stat(out, "regions") == 1);
    CHECK(stat(out, "regions_unfixed") == 0);
    CHECK(stat(out, "iterations") <= 50);
    CHECK(stat(out, "max_move") > 0.1);
    CHECK(stat(out, "max_move") <= 0.1 * stat(out, "iterations") + 1e-9);
    check_untouched(m, *out.mesh, reach(m, start.bad, rings));
    const std::size_t cells = m.cell_count();
    CHECK(cell_array(*out.mesh, "repair_unfixed").values == std::vector<double>(cells, 0.0));
    const auto& region = cell_array(*out.mesh, "repair_region").values;
    for (std::size_t c = 0; c < cells; ++c)
      CHECK(region[c] == (std::binary_search(start.bad.begin(), start.bad.end(), std::int64_t(c)) ? 0.0 : -1.0));
  }
}

TEST_CASE("repair fixes two separate tangled regions of one block, each alone, and nothing between them moves", "[mesh][repair]") {
  auto m = block(12, 4, 4);
  m.points[node_at(12, 4, 2, 2, 2)][2] += 1.3;
  m.points[node_at(12, 4, 10, 2, 2)][0] -= 1.4;  // through the faces x = 9 of its left elements
  const auto start = measure(m);
  REQUIRE(start.invalid >= 8);
  const auto out = repair(m);
  const auto end = measure(*out.mesh);
  CHECK(end.invalid == 0);
  CHECK(end.poor == 0);
  CHECK(stat(out, "regions") == 2);
  CHECK(stat(out, "regions_unfixed") == 0);
  check_untouched(m, *out.mesh, reach(m, start.bad, 2));
  // the nodes x = 6 are beyond both regions' two rings
  for (std::size_t n = 0; n < m.points.size(); ++n)
    if (m.points[n][0] == 6) CHECK(out.mesh->points[n] == m.points[n]);
}

TEST_CASE("repair untangles a wedge block with a node pushed through a face", "[mesh][repair]") {
  auto m = block(6, 6, 4, true);
  REQUIRE(measure(m).invalid == 0);
  REQUIRE(measure(m).poor == 0);
  m.points[node_at(6, 6, 2, 3, 2)][2] += 1.2;
  m.points[node_at(6, 6, 2, 3, 2)][0] += 0.4;
  const auto start = measure(m);
  REQUIRE(start.invalid > 0);
  const auto out = repair(m);
  const auto end = measure(*out.mesh);
  CHECK(end.invalid == 0);
  CHECK(end.poor == 0);
  CHECK(stat(out, "regions_unfixed") == 0);
  check_untouched(m, *out.mesh, reach(m, start.bad, 2));
}

TEST_CASE("surface nodes slide in their tangent plane, or stay fixed, as surface_motion says", "[mesh][repair]") {
  auto m = block(4, 4, 2);
  std::vector<std::int64_t> top;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i) top.push_back(node_at(4, 4, i, j, 2));
  m.node_sets["top"] = top;
  m.points[node_at(4, 4, 2, 2, 2)][0] += 1.4;  // a top node dragged along the surface past its neighbour
  const auto start = measure(m);
  REQUIRE(start.invalid > 0);

  RepairParams slide;
  slide.surface_sets = {"top"};
  const auto slid = repair(m, slide);
  CHECK(measure(*slid.mesh).invalid == 0);
  CHECK(measure(*slid.mesh).poor == 0);
  for (auto n : top) CHECK(slid.mesh->points[n][2] == Approx(2.0).margin(1e-12));
  CHECK(slid.mesh->points[node_at(4, 4, 2, 2, 2)][0] < m.points[node_at(4, 4, 2, 2, 2)][0] - 0.3);

  // fixed: the top nodes stay where they are, only the layer below may move (whether that can make the
  // folded top faces' elements valid or not, the report says so and never makes things worse)
  RepairParams fixed = slide;
  fixed.surface_motion = "fixed";
  const auto kept = repair(m, fixed);
  for (auto n : top) CHECK(kept.mesh->points[n] == m.points[n]);
  const auto left = measure(*kept.mesh);
  CHECK(left.invalid <= start.invalid);
  CHECK(stat(kept, "unfixed_elements") == static_cast<double>(left.bad.size()));
  CHECK(stat(kept, "regions_unfixed") == (left.bad.empty() ? 0 : 1));
}

TEST_CASE("a region that cannot be fixed is reported by element, its best state kept, and fails only on request", "[mesh][repair]") {
  // one inverted hexahedron whose nodes are all fixed surface nodes
  Mesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  m.add_cell(CellType::Hexahedron, {0, 3, 2, 1, 4, 7, 6, 5});  // mirrored: inverted
  m.node_sets["skin"] = {0, 1, 2, 3, 4, 5, 6, 7};
  for (const char* motion : {"fixed", "slide"}) {  // a hexahedron's nodes are all corners: none may slide
    RepairParams p;
    p.surface_sets = {"skin"};
    p.surface_motion = motion;
    const auto out = repair(m, p);
    CHECK(out.mesh->points == m.points);
    CHECK(stat(out, "regions_unfixed") == 1);
    CHECK(stat(out, "unfixed_elements") == 1);
    CHECK(stat(out, "invalid_after") == 1);
    CHECK(stat(out, "nodes_moved") == 0);
    CHECK(cell_array(*out.mesh, "repair_unfixed").values == std::vector<double>{1.0});
    p.on_failure = "error";
    try {
      repair(m, p);
      FAIL("no error");
    } catch (const Error& e) {
      CHECK(std::string(e.what()) == "mesh.repair could not fix 1 of 1 regions: elements 0 (0-based) are still "
                                     "invalid or have JR < 0.03");
    }
  }

  // too few steps for the block's tangle: not fixed, never worse than the start
  auto tangled = block(4, 4, 4);
  tangled.points[node_at(4, 4, 2, 2, 2)][2] += 2.5;
  RepairParams short_budget;
  short_budget.max_iterations = 3;
  const auto out = repair(tangled, short_budget);
  CHECK(stat(out, "regions_unfixed") == 1);
  CHECK(stat(out, "invalid_after") <= 4);
  CHECK(stat(out, "max_move") <= 0.3 + 1e-12);
  CHECK(stat(out, "iterations") == 3);
}

TEST_CASE("a valid mesh passes unchanged and an unknown surface set is an error naming the sets", "[mesh][repair]") {
  const auto m = block(2, 2, 2);
  const auto out = repair(m);
  CHECK(out.mesh->points == m.points);
  CHECK(stat(out, "regions") == 0);
  CHECK(stat(out, "max_move") == 0);
  auto labelled = m;
  labelled.node_sets["bone"] = {0};
  RepairParams p;
  p.surface_sets = {"skin"};
  try {
    repair(labelled, p);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "surface_sets names node set 'skin', which the mesh does not have (it has bone)");
  }
}

TEST_CASE("repair drops mesh.quality's stale cell arrays and keeps the others", "[mesh][repair]") {
  auto m = block(1, 1, 1);
  m.cell_data.push_back({"jacobian_ratio", 1, {1.0}});
  m.cell_data.push_back({"material", 1, {3.0}});
  const auto out = repair(m);
  std::vector<std::string> names;
  for (const auto& a : out.mesh->cell_data) names.push_back(a.name);
  CHECK(names == std::vector<std::string>{"material", "repair_region", "repair_unfixed"});
}

TEST_CASE("repair leaves the shared face model, warped by a smooth random field, with no invalid and no JR < 0.03 element", "[mesh][repair][shared]") {
  const std::filesystem::path node = std::filesystem::path(MF_SHARED_DATA) / "mesh" / "face.node";
  if (!std::filesystem::exists(node)) {
    WARN("skipped: " << node << " absent");
    return;
  }
  static Registry registry;
  register_types(registry);
  register_io_formats(registry);
  auto raw = std::dynamic_pointer_cast<const Mesh>(nodes::io::read_any(registry, node));
  REQUIRE(raw);
  Mesh face = *raw;
  for (auto& x : face.points)
    for (auto& c : x) c *= 1000;  // metres -> mm: max_step_mm is in mm
  face.node_sets["skin"] = boundary_nodes(face);
  Mesh warped = face;
  smooth_random_warp(warped, 0.7, 30, 11);  // 0.7 mm waves of 30 mm on a 160 mm face: a few bad elements
  const auto start = measure(warped);
  REQUIRE(start.invalid > 0);
  REQUIRE(start.poor <= warped.cell_count() / 100);  // the issue's <= 1 % before repair

  for (const char* surface : {"free", "slide"}) {
    RepairParams p;
    if (std::string(surface) == "slide") p.surface_sets = {"skin"};
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = repair(warped, p);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "face model, 0.7 mm / 30 mm random field, surface nodes " << surface << ": invalid " << start.invalid
              << ", JR < 0.03 " << start.poor << " -> " << out.stats->summary() << " in " << seconds << " s\n";
    const auto end = measure(*out.mesh);
    CHECK(end.invalid == 0);
    CHECK(end.poor == 0);
    CHECK(stat(out, "regions_unfixed") == 0);
    CHECK(stat(out, "max_move") <= 0.1 * 50 + 1e-9);
    check_untouched(warped, *out.mesh, reach(warped, start.bad, 2));
    if (std::string(surface) != "slide") continue;
    // a sliding node moves in its tangent plane (crease line) at the start: nothing off it
    const NodeCells around(warped);
    double off = 0;
    for (auto n : warped.node_sets.at("skin")) {
      const auto P = surface_projector(warped, around, n);
      std::array<double, 3> d;
      for (int a = 0; a < 3; ++a) d[a] = out.mesh->points[n][a] - warped.points[n][a];
      for (int r = 0; r < 3; ++r) off = std::max(off, std::abs(d[r] - (P[3 * r] * d[0] + P[3 * r + 1] * d[1] + P[3 * r + 2] * d[2])));
    }
    CHECK(off < 1e-9);
  }
}
