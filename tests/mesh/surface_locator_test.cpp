// The point-to-triangle distance, the BVH's nearest-point search against brute force, and the sign.
#include <catch2/catch.hpp>

#include <random>

#include "nodes/mesh/surface_locator.h"
#include "nodes/types/surface_measures.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }

// Reference distance: the plane's foot if it falls inside the triangle, else the nearest of the edges.
double reference_distance(const P3& p, const P3& a, const P3& b, const P3& c) {
  const auto segment = [&](const P3& u, const P3& v) {
    const P3 d = sub(v, u);
    const double len2 = dot(d, d);
    const double t = len2 > 0 ? std::clamp(dot(sub(p, u), d) / len2, 0.0, 1.0) : 0.0;
    return dist(p, {u[0] + t * d[0], u[1] + t * d[1], u[2] + t * d[2]});
  };
  double best = std::min({segment(a, b), segment(b, c), segment(c, a)});
  const P3 n = cross(sub(b, a), sub(c, a));
  const double n2 = dot(n, n);
  if (n2 > 1e-20) {
    const double h = dot(sub(p, a), n) / n2;
    const P3 foot{p[0] - h * n[0], p[1] - h * n[1], p[2] - h * n[2]};
    const bool inside = dot(cross(sub(b, a), sub(foot, a)), n) >= 0 && dot(cross(sub(c, b), sub(foot, b)), n) >= 0 &&
                        dot(cross(sub(a, c), sub(foot, c)), n) >= 0;
    if (inside) best = std::min(best, std::abs(h) * std::sqrt(n2));
  }
  return best;
}

}  // namespace

TEST_CASE("the closest point on a triangle is at the reference distance for random points and triangles, slivers included", "[mesh][surface_locator]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2, 2);
  const auto random_point = [&] { return P3{u(rng), u(rng), u(rng)}; };
  for (int trial = 0; trial < 20000; ++trial) {
    P3 a = random_point(), b = random_point(), c = random_point();
    if (trial % 10 == 0) c = {a[0] + 1e-9 * u(rng), a[1], a[2]};                                      // two corners together
    if (trial % 10 == 1) c = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};        // collinear
    if (trial % 10 == 2) b = c = a;                                                                    // a point
    const P3 p = random_point();
    const auto q = closest_on_triangle(p, a, b, c);
    INFO("trial " << trial);
    REQUIRE(dist(p, q.point) == Approx(reference_distance(p, a, b, c)).margin(1e-9));
  }
}

TEST_CASE("the BVH finds the same nearest distance as brute force over every triangle", "[mesh][surface_locator]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-30, 30), small(-1.5, 1.5);
  // a sphere plus a random triangle soup around it: varied sizes, overlaps, far and near queries
  Surface s = icosphere({1, 2, 3}, 12, 3);
  for (int t = 0; t < 300; ++t) {
    const P3 c{u(rng), u(rng), u(rng)};
    const auto base = static_cast<std::int64_t>(s.points.size());
    for (int k = 0; k < 3; ++k) s.points.push_back({c[0] + small(rng), c[1] + small(rng), c[2] + small(rng)});
    s.triangles.push_back({base, base + 1, base + 2});
  }
  const SurfaceLocator locator(s);
  std::uniform_real_distribution<double> far(-80, 80);
  for (int q = 0; q < 2000; ++q) {
    const P3 p = q % 4 == 0 ? P3{far(rng), far(rng), far(rng)} : P3{u(rng), u(rng), u(rng)};
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : s.triangles)
      best = std::min(best, dist(p, closest_on_triangle(p, s.points[t[0]], s.points[t[1]], s.points[t[2]]).point));
    const auto hit = locator.nearest(p);
    INFO("query " << q);
    REQUIRE(hit.distance == Approx(best).margin(1e-12));
    REQUIRE(dist(p, hit.point) == Approx(hit.distance).margin(1e-12));
  }
}

TEST_CASE("signed distances are positive outside and negative inside a cube, near its edges and corners too", "[mesh][surface_locator]") {
  const Surface cube = box({0, 0, 0}, {10, 10, 10});
  REQUIRE(enclosed_volume(cube) == Approx(1000.0));
  const SurfaceLocator locator(cube);
  // a lattice of points around and inside, offset so none lies on a face; corners and edges are the
  // features whose face normals disagree, which the pseudo-normal resolves
  int checked = 0;
  for (double x = -2.3; x <= 12.3; x += 0.7)
    for (double y = -2.3; y <= 12.3; y += 0.7)
      for (double z = -2.3; z <= 12.3; z += 0.7) {
        const bool inside = x > 0 && x < 10 && y > 0 && y < 10 && z > 0 && z < 10;
        const auto hit = locator.nearest({x, y, z});
        const double to_box = inside ? std::min({x, 10 - x, y, 10 - y, z, 10 - z})
                                     : std::hypot(std::max({-x, 0.0, x - 10}), std::max({-y, 0.0, y - 10}),
                                                  std::max({-z, 0.0, z - 10}));
        INFO("point " << x << ", " << y << ", " << z);
        REQUIRE(hit.distance == Approx(to_box).margin(1e-9));
        REQUIRE((hit.signed_distance > 0) == !inside);
        ++checked;
      }
  CHECK(checked == 9261);
}

TEST_CASE("signed distances of points at known offsets from a fine icosphere have the offset's sign and size", "[mesh][surface_locator]") {
  const double r = 20;
  const Surface sphere = icosphere({0, 0, 0}, r, 5);  // 20480 triangles, chord sag < 0.02 mm
  const SurfaceLocator locator(sphere);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int q = 0; q < 500; ++q) {
    P3 d{g(rng), g(rng), g(rng)};
    const double n = std::hypot(d[0], d[1], d[2]);
    const double offset = (q % 2 ? 1 : -1) * (0.2 + 0.01 * (q % 300));
    const P3 p{(r + offset) * d[0] / n, (r + offset) * d[1] / n, (r + offset) * d[2] / n};
    const auto hit = locator.nearest(p);
    REQUIRE(hit.signed_distance == Approx(offset).margin(0.03));
  }
  // at the sphere's own vertices pushed along their normal: outside the nearest feature is the vertex
  // itself; inside a face of its fan is slightly nearer
  for (std::size_t v = 0; v < sphere.points.size(); v += 97)
    for (const double offset : {-0.5, 0.5}) {
      const auto& x = sphere.points[v];
      const P3 p{x[0] * (1 + offset / r), x[1] * (1 + offset / r), x[2] * (1 + offset / r)};
      REQUIRE(locator.nearest(p).signed_distance == Approx(offset).margin(offset > 0 ? 1e-9 : 1e-3));
    }
}

TEST_CASE("a locator refuses an empty surface and a triangle naming a missing point", "[mesh][surface_locator]") {
  CHECK_THROWS_WITH(SurfaceLocator(Surface{}), "the surface has no triangles");
  Surface bad = box({0, 0, 0}, {1, 1, 1});
  bad.triangles[3][1] = 8;
  CHECK_THROWS_WITH(SurfaceLocator(bad), "surface triangle 3 uses point 8 of 8");
}
