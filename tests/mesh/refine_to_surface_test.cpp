// Tests of nodes/mesh/refine_to_surface: a block's boundary fitted onto a moved box surface.
#include <catch2/catch.hpp>

#include <cmath>

#include "framework/error.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/mesh/refine_to_surface.h"
#include "nodes/mesh/boundary.h"
#include "tests/mesh/surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using Point = mf::test::P3;

namespace {

// The target: the block's own surface (half-width 10 mm) scaled by 1.06, shifted and bulged by up to 0.6 mm.
Surface target() {
  return test::box_surface(10, 20, [](const Point& x) {
    const double bulge = 0.6 * std::cos(x[0] / 10 * 1.5) * std::cos(x[1] / 10 * 1.5);
    return Point{1.06 * x[0] + 0.4, 1.06 * x[1] - 0.3, 1.06 * x[2] + 0.2 + (x[2] > 0 ? bulge : 0.0)};
  });
}

RefineIn input(const Mesh& mesh, const Surface& surface) {
  return {std::make_shared<const Mesh>(mesh), std::make_shared<const Surface>(surface), nullptr};
}

}  // namespace

TEST_CASE("refinement brings a block's boundary onto a moved surface and keeps every element valid", "[mesh][refine]") {
  Mesh block = *test::hex_block({8, 8, 8}, 2.5, {-10, -10, -10});  // 20 mm, 729 nodes, 488 on the boundary
  block.node_sets["skin"] = boundary_nodes(block);
  const Surface surface = target();
  RefineParams p;
  p.spacing_mm = 20;
  const auto out = refine_to_surface_run(input(block, surface), p, null_context());

  const double before = *out.stats->get("skin_mean_before"), after = *out.stats->get("skin_mean_after");
  INFO("mean distance " << before << " -> " << after << " mm, max after " << *out.stats->get("skin_max_after"));
  CHECK(before > 0.4);
  CHECK(after < 0.05);
  CHECK(*out.stats->get("skin_max_after") < 0.3);
  CHECK(*out.stats->get("skin_excluded") == 0);
  // The table holds the same figures, and topology and sets are unchanged.
  REQUIRE(out.errors->cells.size() == 1);
  CHECK(out.errors->cells[0][0] == "skin");
  CHECK(out.mesh->connectivity == block.connectivity);
  CHECK(out.mesh->node_sets == block.node_sets);
  for (const auto& e : mesh_quality(*out.mesh)) CHECK(e.min_det > 0);
}

TEST_CASE("refinement fits two sets to two surfaces at once", "[mesh][refine]") {
  Mesh block = *test::hex_block({6, 6, 6}, 2, {-6, -6, -6});
  // "top" = the boundary nodes at z = +6, "bottom" at z = -6; each pulled to its own plane patch.
  for (auto n : boundary_nodes(block)) {
    if (block.points[n][2] > 5.9) block.node_sets["top"].push_back(n);
    if (block.points[n][2] < -5.9) block.node_sets["bottom"].push_back(n);
  }
  const auto plane = [](double z) {
    return test::box_surface(8, 8, [z](const Point& x) { return Point{x[0], x[1], x[2] > 7.9 ? z : -100.0}; });
  };
  RefineParams p;
  p.set = "top", p.set2 = "bottom";
  p.spacing_mm = 12;
  RefineIn in = input(block, plane(6.8));
  in.surface2 = std::make_shared<const Surface>(plane(-6.5));
  const auto out = refine_to_surface_run(in, p, null_context());
  CHECK(*out.stats->get("top_mean_after") < 0.05);
  CHECK(*out.stats->get("bottom_mean_after") < 0.05);
  CHECK(out.errors->cells.size() == 2);
}

TEST_CASE("refinement says which set is missing and when no node is near its surface", "[mesh][refine]") {
  Mesh block = *test::hex_block({2, 2, 2}, 5, {-5, -5, -5});
  block.node_sets["boundary"] = boundary_nodes(block);
  const Surface surface = target();
  RefineParams p;
  CHECK_THROWS_WITH(refine_to_surface_run(input(block, surface), p, null_context()),
                    "the mesh has no node set 'skin' to fit to input 'surface' (its node sets: boundary)");
  p.set = "boundary";
  // The block in metres: 1000x too small, every node about 10 mm from the surface.
  for (auto& x : block.points)
    for (auto& c : x) c /= 1000;
  p.max_distance_mm = 5;
  try {
    refine_to_surface_run(input(block, surface), p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::StartsWith("none of the 26 nodes of set 'boundary' is within 5 mm of input 'surface'"));
    CHECK_THAT(e.help(), Catch::Contains("1000x too small"));
  }
}
