// Tests of nodes/mesh/align: ICP recovers known maps from landmarks and from principal axes.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/mesh/align.h"
#include "tests/mesh/surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using Point = mf::test::P3;

namespace {

// An asymmetric closed shape: a 20 x 12 x 8 mm box whose top face has a bump near its +x end.
Point shape(const Point& x) {
  const double bump = x[2] > 0.99 ? 2.0 * std::exp(-((x[0] - 0.5) * (x[0] - 0.5) + x[1] * x[1]) / 0.1) : 0.0;
  return {10 * x[0], 6 * x[1], 4 * x[2] + bump};
}

// The known similarity: 25 degrees about (1, 2, 2)/3, scale 1.3, then a shift.
Affine known_similarity() {
  const double a = 25 * std::acos(-1.0) / 180, c = std::cos(a), s = std::sin(a);
  const double u[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3};
  Affine m{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      const double cross[3][3] = {{0, -u[2], u[1]}, {u[2], 0, -u[0]}, {-u[1], u[0], 0}};
      m[4 * r + k] = 1.3 * ((r == k ? c : 0.0) + s * cross[r][k] + (1 - c) * u[r] * u[k]);
    }
  m[3] = 12, m[7] = -40, m[11] = 7.5;
  return m;
}

// The shape's vertices as a mesh with node set "skin", and the surface moved by `m`.
std::pair<Mesh, Surface> case_for(const Affine& m) {
  const Surface raw = test::box_surface(1, 12, shape);
  Mesh mesh;
  mesh.points = raw.points;
  for (std::size_t i = 0; i < raw.points.size(); ++i) mesh.node_sets["skin"].push_back(static_cast<std::int64_t>(i));
  Surface moved = raw;
  for (auto& p : moved.points) p = map_point(m, p);
  return {mesh, moved};
}

double worst_node_error(const Mesh& out, const Mesh& in, const Affine& m) {
  double worst = 0;
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const auto y = map_point(m, in.points[i]);
    worst = std::max(worst, std::hypot(out.points[i][0] - y[0], out.points[i][1] - y[1], out.points[i][2] - y[2]));
  }
  return worst;
}

}  // namespace

TEST_CASE("the least-squares map of point pairs is exact for a similarity and an affine map", "[mesh][align]") {
  const Affine m = known_similarity();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<Point> from, to;
  for (int i = 0; i < 10; ++i) {
    from.push_back({u(rng), u(rng), u(rng)});
    to.push_back(map_point(m, from.back()));
  }
  for (const char* kind : {"similarity", "affine"}) {
    const Affine fit = fit_map(from, to, kind);
    for (int k = 0; k < 12; ++k) CHECK(fit[k] == Approx(m[k]).margin(1e-9));
  }
  // Collinear pairs cannot fix a rotation about their line.
  std::vector<Point> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  CHECK_THROWS_WITH(fit_map(line, line, "rigid"), Catch::StartsWith("a rigid map needs at least 3 point pairs that are not all on one line"));
}

TEST_CASE("ICP from three rough landmarks recovers a known similarity", "[mesh][align]") {
  const Affine m = known_similarity();
  auto [mesh, surface] = case_for(m);
  AlignParams p;
  // Three nodes and where they land, each off by about 1.5 mm (landmarks picked by hand are rough).
  for (std::int64_t node : {0, 400, 800}) {
    const auto y = map_point(m, mesh.points[node]);
    for (double v : {static_cast<double>(node), y[0] + 1, y[1] - 1, y[2] + 0.5}) p.landmarks.push_back(v);
  }
  p.trim_fraction = 0;
  const auto out = align_run({std::make_shared<const Mesh>(mesh), std::make_shared<const Surface>(surface)}, p, null_context());
  INFO("start " << *out.stats->get("distance_start") << " mm, end " << *out.stats->get("distance_mean"));
  CHECK(*out.stats->get("distance_start") > 0.3);
  CHECK(*out.stats->get("distance_mean") < 1e-3);
  CHECK(*out.stats->get("scale") == Approx(1.3).epsilon(1e-4));
  CHECK(worst_node_error(*out.mesh, mesh, m) < 0.01);
}

TEST_CASE("ICP from the principal axes recovers a rigid map of an asymmetric shape", "[mesh][align]") {
  Affine m = known_similarity();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) m[4 * r + k] /= 1.3;
  auto [mesh, surface] = case_for(m);
  AlignParams p;
  p.transform = "rigid";
  const auto out = align_run({std::make_shared<const Mesh>(mesh), std::make_shared<const Surface>(surface)}, p, null_context());
  CHECK(*out.stats->get("distance_mean") < 1e-3);
  CHECK(*out.stats->get("scale") == Approx(1).epsilon(1e-9));
  CHECK(worst_node_error(*out.mesh, mesh, m) < 0.01);
}

TEST_CASE("align refuses a mesh in metres under a rigid map, and malformed landmarks", "[mesh][align]") {
  auto [mesh, surface] = case_for(known_similarity());
  for (auto& x : mesh.points)
    for (auto& c : x) c /= 1000;
  AlignParams p;
  p.transform = "rigid";
  const AlignIn in{std::make_shared<const Mesh>(mesh), std::make_shared<const Surface>(surface)};
  try {
    align_run(in, p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("the mesh is about 1300x smaller than the surface"));
    CHECK_THAT(e.help(), Catch::Contains("units: m"));
  }
  p.transform = "similarity";
  p.landmarks = {1, 2, 3};
  CHECK_THROWS_WITH(align_run(in, p, null_context()), "param 'landmarks' has 3 numbers, not a multiple of 4");
  p.landmarks = {1e6, 0, 0, 0};
  CHECK_THROWS_WITH(align_run(in, p, null_context()), Catch::StartsWith("landmark 1 names node 1000000, but the mesh has nodes 0.."));
}
