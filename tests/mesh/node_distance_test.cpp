// mesh.node_distance: per-node distances between two meshes of one topology.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/mesh/node_distance.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

const DataArray& point_array(const Mesh& m, const std::string& name) {
  for (const auto& a : m.point_data)
    if (a.name == name) return a;
  FAIL("no point data " << name);
  throw 0;
}

}  // namespace

TEST_CASE("node distances of a mesh moved by known offsets are exact, with their statistics", "[mesh][node_distance]") {
  const Mesh ref = centred_hex_block(3, 2.0);  // 64 nodes
  Mesh moved = ref;
  // node i moves by (3, 4, 0) x (i % 4) / 4: distances 0, 1.25, 2.5, 3.75 mm, 16 nodes each
  for (std::size_t i = 0; i < moved.points.size(); ++i) {
    const double f = static_cast<double>(i % 4) / 4;
    moved.points[i][0] += 3 * f, moved.points[i][1] += 4 * f;
  }
  const auto out = node_distance_run({std::make_shared<const Mesh>(moved), std::make_shared<const Mesh>(ref)}, {}, null_context());
  const auto& d = point_array(*out.mesh, "node_error");
  const auto& v = point_array(*out.mesh, "node_error_vector");
  REQUIRE(v.components == 3);
  for (std::size_t i = 0; i < ref.points.size(); ++i) {
    CHECK(d.values[i] == Approx(5.0 * static_cast<double>(i % 4) / 4));
    CHECK(v.values[3 * i] == Approx(3.0 * static_cast<double>(i % 4) / 4));
  }
  CHECK(out.stats->get("count").value() == 64);
  CHECK(out.stats->get("mean").value() == Approx(1.875));
  CHECK(out.stats->get("max").value() == Approx(3.75));
  CHECK(out.stats->get("median").value() == Approx(1.875));  // halfway between 1.25 and 2.5
  CHECK(out.stats->get("sigma").value() == Approx(std::sqrt((1.875 * 1.875 + 0.625 * 0.625) / 2)));
  CHECK_FALSE(out.stats->get("signed_mean"));
  CHECK(out.mesh->points == moved.points);
}

TEST_CASE("node distances can be limited to a node set or the boundary; the others are NaN", "[mesh][node_distance]") {
  const Mesh ref = centred_hex_block(2, 1.0);  // 27 nodes, 26 on the boundary
  Mesh moved = ref;
  for (auto& x : moved.points) x[2] += 0.5;
  const auto a = std::make_shared<const Mesh>(moved), b = std::make_shared<const Mesh>(ref);
  NodeDistanceParams boundary;
  boundary.nodes = "boundary";
  const auto out = node_distance_run({a, b}, boundary, null_context());
  CHECK(out.stats->get("count").value() == 26);
  const auto& d = point_array(*out.mesh, "node_error");
  CHECK(std::isnan(d.values[13]));  // the centre node
  CHECK(d.values[0] == Approx(0.5));
  NodeDistanceParams set;
  set.node_set = "boundary";
  set.array = "err";
  const auto by_set = node_distance_run({a, b}, set, null_context());
  CHECK(by_set.stats->get("count").value() == 26);
  CHECK(point_array(*by_set.mesh, "err").values[0] == Approx(0.5));
}

TEST_CASE("a reference with other nodes or other elements is refused, naming what differs", "[mesh][node_distance]") {
  const Mesh ref = centred_hex_block(2, 1.0);
  const auto a = std::make_shared<const Mesh>(ref);
  const auto smaller = std::make_shared<const Mesh>(centred_hex_block(1, 1.0));
  CHECK_THROWS_WITH(node_distance_run({a, smaller}, {}, null_context()), "the reference has 8 nodes and the mesh 27");
  Mesh shuffled = ref;
  std::swap(shuffled.connectivity[0], shuffled.connectivity[1]);
  CHECK_THROWS_WITH(node_distance_run({a, std::make_shared<const Mesh>(shuffled)}, {}, null_context()),
                    "the reference's elements are not the mesh's (other types or other nodes)");
}
