// mesh.surface_distance: on spheres (an isosurface and points at known offsets), node choice, stats.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/image/isosurface.h"
#include "nodes/mesh/surface_distance.h"
#include "nodes/mesh/surface_locator.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

const DataArray& point_array(const Mesh& m, const std::string& name) {
  for (const auto& a : m.point_data)
    if (a.name == name) return a;
  FAIL("no point array " << name);
  throw;
}

std::shared_ptr<Mesh> point_cloud(std::vector<P3> points) {
  auto m = std::make_shared<Mesh>();
  m->points = std::move(points);
  return m;
}

std::shared_ptr<const Surface> sphere_isosurface(const P3& c, double r) {
  Grid g;
  g.dims = {40, 40, 40};
  g.spacing = {1.0, 1.0, 1.0};
  g.origin = {c[0] - 19.5, c[1] - 19.5, c[2] - 19.5};
  return nodes::image::isosurface_run({distance_ball(g, c, r)}, {.threshold = 0.0}, null_context()).surface;
}

SurfaceDistanceParams all_nodes(std::string array = "surface_distance") {
  SurfaceDistanceParams p;
  p.nodes = "all";
  p.array = std::move(array);
  return p;
}

}  // namespace

TEST_CASE("the vertices of a ball's isosurface are within 0.05 mm of the analytic sphere", "[mesh][surface_distance]") {
  const P3 c{3, -4, 5};
  const double r = 12;
  const auto iso = sphere_isosurface(c, r);
  const auto fine = std::make_shared<Surface>(icosphere(c, r, 6));  // chord sag r (1 - cos(0.009)) < 0.001 mm
  const auto out = surface_distance_run({point_cloud(iso->points), fine, nullptr}, all_nodes(), null_context());
  CHECK(out.stats->get("count").value() == static_cast<double>(iso->points.size()));
  CHECK(out.stats->get("max").value() < 0.05);
  CHECK(out.stats->get("mean").value() < 0.02);
}

TEST_CASE("points at known offsets from a ball's isosurface get their offsets as signed distances", "[mesh][surface_distance]") {
  const P3 c{0.3, 0.1, -0.2};
  const double r = 12;
  const auto iso = sphere_isosurface(c, r);
  std::vector<P3> points;
  std::vector<double> offsets;
  for (int n = 0; n < 400; ++n) {
    // a spiral of directions over the sphere, offsets from -3 to +3 mm
    const double z = -1 + (2.0 * n + 1) / 400, phi = n * 2.399963;
    const double s = std::sqrt(1 - z * z), offset = -3 + 6.0 * (n % 61) / 60;
    offsets.push_back(offset);
    points.push_back({c[0] + (r + offset) * s * std::cos(phi), c[1] + (r + offset) * s * std::sin(phi), c[2] + (r + offset) * z});
  }
  const auto out = surface_distance_run({point_cloud(points), iso, nullptr}, all_nodes("d"), null_context());
  const auto& d = point_array(*out.mesh, "d");
  const auto& signed_d = point_array(*out.mesh, "d_signed");
  double mean = 0, signed_mean = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    INFO("point " << i << " at offset " << offsets[i]);
    REQUIRE(signed_d.values[i] == Approx(offsets[i]).margin(0.05));
    REQUIRE(d.values[i] == Approx(std::abs(offsets[i])).margin(0.05));
    if (offsets[i] != 0) REQUIRE((signed_d.values[i] > 0) == (offsets[i] > 0));
    mean += std::abs(offsets[i]) / 400;
    signed_mean += offsets[i] / 400;
  }
  CHECK(out.stats->get("mean").value() == Approx(mean).margin(0.05));
  CHECK(out.stats->get("signed_mean").value() == Approx(signed_mean).margin(0.05));
  CHECK(out.stats->get("max").value() == Approx(3.0).margin(0.05));
}

TEST_CASE("distance statistics are the mean, median, 95th percentile, max and population sd of the distances", "[mesh][surface_distance]") {
  std::vector<double> d, s;
  for (int i = 1; i <= 21; ++i) d.push_back(i), s.push_back(i % 2 ? i : -i);
  const Scalars stats = distance_stats(d, s);
  CHECK(stats.get("count").value() == 21);
  CHECK(stats.get("mean").value() == Approx(11.0));
  CHECK(stats.get("median").value() == Approx(11.0));
  CHECK(stats.get("p95").value() == Approx(20.0));  // rank 0.95 * 20 = 19 (0-based): the value 20
  CHECK(stats.get("max").value() == 21);
  CHECK(stats.get("sigma").value() == Approx(std::sqrt(440.0 / 12.0)));  // (n^2 - 1) / 12 for 1..n
  CHECK(stats.get("signed_mean").value() == Approx(11.0 / 21.0));
  CHECK(distance_stats({1.0, 2.0}, {1.0, 2.0}).get("p95").value() == Approx(1.95));
}

TEST_CASE("without a node set the boundary nodes are measured, a named set measures its nodes and NaN marks the rest", "[mesh][surface_distance]") {
  auto block = hex_block({4, 4, 4}, 2.5);
  const auto cube = std::make_shared<Surface>(box({0, 0, 0}, {10, 10, 10}));
  const auto boundary = surface_distance_run({block, cube, nullptr}, {}, null_context());
  CHECK(boundary.stats->get("count").value() == 125 - 27);
  CHECK(boundary.stats->get("max").value() == Approx(0.0).margin(1e-12));
  const auto all = surface_distance_run({block, cube, nullptr}, all_nodes(), null_context());
  CHECK(all.stats->get("count").value() == 125);
  CHECK(all.stats->get("max").value() == Approx(5.0));  // the centre node
  CHECK(all.stats->get("signed_mean").value() < 0);     // every node is inside or on the cube

  block->node_sets["centre"] = {62};
  const auto one = surface_distance_run({block, cube, nullptr}, {.node_set = "centre"}, null_context());
  const auto& d = point_array(*one.mesh, "surface_distance");
  CHECK(d.values[62] == Approx(5.0));
  CHECK(point_array(*one.mesh, "surface_distance_signed").values[62] == Approx(-5.0));
  CHECK(std::isnan(d.values[0]));
  CHECK(std::count_if(d.values.begin(), d.values.end(), [](double v) { return !std::isnan(v); }) == 1);
  CHECK_THROWS_WITH(surface_distance_run({block, cube, nullptr}, {.node_set = "skin"}, null_context()),
                    "node_set 'skin' is not in the mesh; its node sets are 'centre'");
}

TEST_CASE("with an image given only the nodes inside its extent are measured", "[mesh][surface_distance]") {
  auto block = hex_block({4, 4, 4}, 2.5);
  const auto cube = std::make_shared<Surface>(box({0, 0, 0}, {10, 10, 10}));
  Grid g;
  g.dims = {5, 20, 20};  // voxel boxes cover x in [-0.5, 4.5]: the node layers x = 0, 2.5
  g.origin = {0, 0, 0};
  auto image = std::make_shared<Image>(g);
  const auto out = surface_distance_run({block, cube, image}, all_nodes(), null_context());
  CHECK(out.stats->get("count").value() == 50);
  CHECK(out.stats->get("skipped").value() == 75);
  const auto& d = point_array(*out.mesh, "surface_distance");
  CHECK(!std::isnan(d.values[1]));  // node (1, 0, 0) at x = 2.5
  CHECK(std::isnan(d.values[2]));   // node (2, 0, 0) at x = 5
  g.origin = {100, 0, 0};
  CHECK_THROWS_WITH(surface_distance_run({block, cube, std::make_shared<Image>(g)}, {}, null_context()),
                    Catch::StartsWith("all 98 measured nodes are outside the 'within' image"));
}

TEST_CASE("nodes measured against a part of a large surface get what the whole surface's index gives", "[mesh][surface_distance]") {
  // A 60 mm ball; the nodes cluster on one side (the index is built over the triangles near them), one
  // node is 45 mm out (farther than the kept region reaches: answered by the whole surface's index).
  const P3 c{1, 2, 3};
  const auto ball = std::make_shared<Surface>(icosphere(c, 60, 5));
  std::vector<P3> points;
  for (int n = 0; n < 300; ++n) {
    const double z = 0.7 + 0.3 * (n % 17) / 16.0, phi = n * 2.399963, s = std::sqrt(1 - z * z);
    const double r = 60 + (-4 + 8.0 * (n % 23) / 22);
    points.push_back({c[0] + r * s * std::cos(phi), c[1] + r * s * std::sin(phi), c[2] + r * z});
  }
  points.push_back({c[0], c[1], c[2] + 105});
  const auto out = surface_distance_run({point_cloud(points), ball, nullptr}, all_nodes("d"), null_context());
  const auto& d = point_array(*out.mesh, "d");
  const auto& signed_d = point_array(*out.mesh, "d_signed");
  const SurfaceLocator whole(*ball);
  for (std::size_t i = 0; i < points.size(); ++i) {
    INFO("point " << i);
    const auto hit = whole.nearest(points[i]);
    REQUIRE(d.values[i] == hit.distance);
    REQUIRE(signed_d.values[i] == hit.signed_distance);
  }
  CHECK(d.values.back() == Approx(45).margin(0.1));
}
