// Tests of nodes/mesh/repair_energy: the analytic ascent direction of both energies against finite
// differences, the region counts, and the optimiser's contract (step bound, best state, fixed nodes).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "nodes/mesh/repair_energy.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

constexpr std::array<double, 9> kIdentity = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// A hexahedron, a wedge on its top and a tetrahedron beside it (VTK positive orders), nodes jittered by
// up to `jitter`; the first `movable` local nodes may move.
RegionProblem three_elements(double jitter, std::size_t movable, unsigned seed) {
  RegionProblem p;
  p.x = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},  // hex 0-7
         {0, 0, 2}, {0, 1, 2},                                                                   // wedge top 8, 9
         {2, 0, 0},                                                                              // tet apex 10
         {1, 0, 2}};                                                                             // wedge top 11
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (auto& x : p.x)
    for (auto& c : x) c += u(rng);
  p.movable = movable;
  p.projector.assign(movable, kIdentity);
  const std::int32_t hex[] = {0, 1, 2, 3, 4, 5, 6, 7};
  const std::int32_t wedge[] = {4, 7, 5, 8, 9, 11};  // bottom (4, 7, 5) clockwise from above, like (0,0)(0,1)(1,0)
  const std::int32_t tet[] = {1, 10, 2, 5};
  p.add_element(CellType::Hexahedron, hex);
  p.add_element(CellType::Wedge, wedge);
  p.add_element(CellType::Tetra, tet);
  return p;
}

// -d/dx log E by central differences, for every movable node.
std::vector<Point3> numeric_descent(const RegionProblem& p, RepairPhase phase, double k) {
  std::vector<Point3> g(p.movable);
  const double h = 1e-6;
  for (std::size_t n = 0; n < p.movable; ++n)
    for (int a = 0; a < 3; ++a) {
      auto plus = p.x, minus = p.x;
      plus[n][a] += h;
      minus[n][a] -= h;
      g[n][a] = -(region_energy(p, plus, phase, k, 0.03, nullptr, nullptr) -
                  region_energy(p, minus, phase, k, 0.03, nullptr, nullptr)) / (2 * h);
    }
  return g;
}

double norm(const std::vector<Point3>& v) {
  double s = 0;
  for (const auto& x : v) s += x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("the analytic ascent of both repair energies points along the finite-difference gradient", "[mesh][repair]") {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto p = three_elements(0.3, 12, seed);
    for (auto phase : {RepairPhase::Regularity, RepairPhase::Quality})
      for (double k : {1.0, 8.0}) {
        std::vector<Point3> ascent;
        region_energy(p, p.x, phase, k, 0.03, &ascent, nullptr);
        const auto numeric = numeric_descent(p, phase, k);
        const double a = norm(ascent), b = norm(numeric);
        REQUIRE(a > 0);
        REQUIRE(b > 0);
        for (std::size_t n = 0; n < p.movable; ++n)
          for (int c = 0; c < 3; ++c) CHECK(ascent[n][c] / a == Approx(numeric[n][c] / b).margin(1e-6));
      }
  }
}

TEST_CASE("corner_neighbours gives corner_jacobians' determinants for every volume element type", "[mesh][repair]") {
  const auto p = three_elements(0.3, 0, 5);
  for (std::size_t e = 0; e < p.types.size(); ++e) {
    std::vector<Point3> corners;
    for (auto i = p.offsets[e]; i < p.offsets[e + 1]; ++i) corners.push_back(p.x[p.nodes[i]]);
    const auto cj = corner_jacobians(p.types[e], corners);
    const auto table = corner_neighbours(p.types[e]);
    REQUIRE(static_cast<int>(table.size()) == cj.count);
    for (std::size_t i = 0; i < table.size(); ++i) {
      Point3 u, v, w;
      for (int a = 0; a < 3; ++a) {
        u[a] = corners[table[i][0]][a] - corners[i][a];
        v[a] = corners[table[i][1]][a] - corners[i][a];
        w[a] = corners[table[i][2]][a] - corners[i][a];
      }
      const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                         u[2] * (v[0] * w[1] - v[1] * w[0]);
      CHECK(det == Approx(cj.det[i]).margin(1e-12));
    }
  }
  CHECK(corner_neighbours(CellType::Quad).empty());
}

TEST_CASE("the region state counts invalid and poor elements and the smallest Jacobian ratio", "[mesh][repair]") {
  auto p = three_elements(0.0, 12, 1);
  RegionState s;
  region_energy(p, p.x, RepairPhase::Quality, 4, 0.03, nullptr, &s);
  CHECK(s.invalid == 0);
  CHECK(s.poor == 0);
  CHECK(s.jr_min == Approx(1.0));
  p.x[10] = {0.5, 0.5, 0};  // the tet's apex through its base (1, 2, 5): inverted
  region_energy(p, p.x, RepairPhase::Quality, 4, 0.03, nullptr, &s);
  CHECK(s.invalid == 1);
  CHECK(s.poor == 1);
  CHECK(s.jr_min == Approx(-1.0));
  CHECK(RegionState{0, 1, 0.01}.better_than(RegionState{1, 1, 0.5}));
  CHECK(RegionState{0, 0, 0.04}.better_than(RegionState{0, 1, 0.9}));
  CHECK(RegionState{0, 0, 0.5}.better_than(RegionState{0, 0, 0.4}));
}

TEST_CASE("the optimiser untangles an inverted tetrahedron in steps of at most max_step_mm, moving only free nodes", "[mesh][repair]") {
  auto p = three_elements(0.0, 12, 1);
  p.x[10] = {0.8, 0.5, 0.2};  // the tet's apex pushed through its base
  // only the apex (local node 10) may move: put it first
  std::swap(p.x[0], p.x[10]);
  for (auto& n : p.nodes) n = n == 0 ? 10 : n == 10 ? 0 : n;
  p.movable = 1;
  p.projector.assign(1, kIdentity);
  const auto start = p.x;
  const auto out = optimise_region(p, {0.03, 0.1, 50}, 50);
  CHECK(out.start.invalid == 1);
  CHECK(out.fixed());
  CHECK(out.best.jr_min >= 0.03);
  CHECK(out.iterations <= 50);
  for (std::size_t n = 1; n < p.x.size(); ++n) CHECK(p.x[n] == start[n]);
  const double moved = std::hypot(p.x[0][0] - start[0][0], p.x[0][1] - start[0][1], p.x[0][2] - start[0][2]);
  CHECK(moved <= 0.1 * out.iterations + 1e-12);
  CHECK(moved > 0.2);  // it had to cross the base plane x = 1 from x = 0.8
}

TEST_CASE("the optimiser keeps the start when its budget is zero or no node may move", "[mesh][repair]") {
  auto p = three_elements(0.0, 0, 1);
  p.x[10] = {0.8, 0.5, 0.2};
  const auto start = p.x;
  const auto out = optimise_region(p, {}, 50);
  CHECK(out.iterations == 0);
  CHECK_FALSE(out.fixed());
  CHECK(p.x == start);
  auto q = three_elements(0.0, 12, 1);
  q.x[10] = {0.8, 0.5, 0.2};
  const auto none = optimise_region(q, {}, 0);
  CHECK(none.iterations == 0);
  CHECK(q.x == start);
}
