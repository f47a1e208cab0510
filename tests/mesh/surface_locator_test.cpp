// Tests of nodes/mesh/surface_locator: closest points against a brute-force search and against geometry.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/mesh/surface_locator.h"
#include "tests/mesh/shapes.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

double brute_force(const Surface& s, const Point& p) {
  double best = 1e300;
  for (const auto& t : s.triangles) {
    const Point q = closest_point_on_triangle(p, s.points[t[0]], s.points[t[1]], s.points[t[2]]);
    best = std::min(best, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
  }
  return best;
}

}  // namespace

TEST_CASE("the closest point of a triangle is found in each Voronoi region", "[mesh][locator]") {
  const Point a{0, 0, 0}, b{2, 0, 0}, c{0, 2, 0};
  auto near = [](const Point& x, const Point& y) {
    return std::abs(x[0] - y[0]) < 1e-12 && std::abs(x[1] - y[1]) < 1e-12 && std::abs(x[2] - y[2]) < 1e-12;
  };
  CHECK(near(closest_point_on_triangle({0.5, 0.5, 3}, a, b, c), {0.5, 0.5, 0}));  // face
  CHECK(near(closest_point_on_triangle({-1, -1, 1}, a, b, c), a));                // vertex regions
  CHECK(near(closest_point_on_triangle({3, -1, 0}, a, b, c), b));
  CHECK(near(closest_point_on_triangle({-1, 3, 0}, a, b, c), c));
  CHECK(near(closest_point_on_triangle({1, -2, 0}, a, b, c), {1, 0, 0}));  // edge ab
  CHECK(near(closest_point_on_triangle({2, 2, 0}, a, b, c), {1, 1, 0}));   // edge bc
  CHECK(near(closest_point_on_triangle({-1, 1, 5}, a, b, c), {0, 1, 0}));  // edge ca
  // A degenerate triangle (a segment) still gives a point of it.
  const Point q = closest_point_on_triangle({1, 1, 0}, a, b, {1, 0, 0});
  CHECK(std::abs(q[1]) < 1e-12);
}

TEST_CASE("the locator agrees with a brute-force search near, inside and far from a sphere", "[mesh][locator]") {
  const Surface s = test::sphere(10, {1, 2, 3});
  const SurfaceLocator locator(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> near(-14, 14), far(-200, 200);
  for (int i = 0; i < 400; ++i) {
    const bool distant = i % 4 == 0;
    const Point p{(distant ? far(rng) : near(rng)) + 1, (distant ? far(rng) : near(rng)) + 2,
                  (distant ? far(rng) : near(rng)) + 3};
    const auto hit = locator.closest(p);
    REQUIRE(hit.distance == Approx(brute_force(s, p)).margin(1e-9));
    // The hit is on its triangle and at the distance it reports.
    const auto& t = s.triangles[hit.triangle];
    const Point q = closest_point_on_triangle(p, s.points[t[0]], s.points[t[1]], s.points[t[2]]);
    CHECK(std::hypot(q[0] - hit.point[0], q[1] - hit.point[1], q[2] - hit.point[2]) < 1e-9);
  }
  // A vertex is at distance 0, and the centre at the radius less the chord sag (< 0.1 mm here).
  CHECK(locator.closest(s.points[100]).distance == Approx(0).margin(1e-12));
  CHECK(locator.closest({1, 2, 3}).distance == Approx(10).margin(0.1));
}

TEST_CASE("a surface without triangles or with a missing vertex is refused", "[mesh][locator]") {
  Surface empty;
  CHECK_THROWS_WITH(SurfaceLocator(empty), "the surface has no triangle");
  Surface bad = test::sphere(1, {0, 0, 0}, 4, 8);
  bad.triangles[3][1] = 999;
  CHECK_THROWS_WITH(SurfaceLocator(bad), Catch::Contains("triangle 3 names vertex 999"));
}
