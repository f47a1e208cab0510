// The surface nodes wired in a graph as the face routines use them: isosurface -> label skin -> distance,
// with surfaces, meshes and images written to .vtp, .stl, .vtu, .inp and .nii.gz.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "tests/graph_support.h"
#include "tests/io/io_test_util.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::test;
namespace fs = std::filesystem;

namespace {

constexpr const char* kGraph = R"(morphflow: 1
doc: skin nodes of a block labelled from a ball's isosurface, then measured against it
inputs:
  image: {type: image}
  mesh: {type: mesh}
nodes:
  skin_surface: {type: image.isosurface, in: {image: image}, params: {threshold: 0.5, sigma_mm: 0.5}}
  skin: {type: mesh.label_nodes, in: {mesh: mesh, surface: skin_surface.surface},
         params: {set: skin, rule: near_surface, distance_mm: 2}}
  error: {type: mesh.surface_distance, in: {mesh: skin.mesh, surface: skin_surface.surface, within: image},
          params: {node_set: skin, array: skin_distance}}
  synthetic: {type: mesh.voxelize, in: {mesh: error.mesh}, params: {spacing_mm: 1}}
outputs:
  mesh: {from: error.mesh, path: out/mesh.vtu}
  mesh_inp: {from: error.mesh, path: out/mesh.inp}
  surface: {from: skin_surface.surface, path: out/skin.vtp}
  surface_stl: {from: skin_surface.surface, path: out/skin.stl}
  synthetic: {from: synthetic.image, path: out/synthetic.nii.gz}
  skin_error: error.stats
)";

}  // namespace

TEST_CASE("a graph labels skin nodes from an isosurface, measures them and writes every surface format", "[mesh][graph]") {
  test::TempDir dir;
  // a 12 mm cube of hexahedra and a ball mask of radius 9: only the cube's 8 corner regions stick out
  Grid g;
  g.dims = {30, 30, 30};
  g.origin = {-14.5, -14.5, -14.5};
  auto ball = distance_ball(g, {0, 0, 0}, 9.0);
  for (auto& v : ball->data) v = v > 0 ? 1.0f : 0.0f;
  test::write_value(*ball, dir / "ball.mfv");
  test::write_value(*hex_block({6, 6, 6}, 2.0, {-6, -6, -6}), dir / "block.mfv");
  {
    std::ofstream(dir / "surface.yaml") << kGraph;
  }
  Overrides o;
  o.inputs = {{"image", (dir / "ball.mfv").string()}, {"mesh", (dir / "block.mfv").string()}};
  Cache cache(dir / "cache");
  const auto report = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), dir / "surface.yaml", o), cache, {});
  REQUIRE(report.ok());
  for (const char* file : {"mesh.vtu", "mesh.inp", "skin.vtp", "skin.stl", "synthetic.nii.gz"})
    CHECK(fs::exists(dir / ("out/" + std::string(file))));
  const auto mesh = std::dynamic_pointer_cast<const Mesh>(test::builtin_registry().reader_for("mesh", dir / "out/mesh.vtu")->read(dir / "out/mesh.vtu", {}));
  REQUIRE(mesh);
  REQUIRE(mesh->node_sets.count("skin"));
  const auto& skin = mesh->node_sets.at("skin");
  CHECK(!skin.empty());
  for (const auto n : skin) CHECK(std::abs(dist(mesh->points[n], {0, 0, 0}) - 9.0) <= 2.5);  // 2 mm + staircase
  bool has_array = false;
  for (const auto& a : mesh->point_data) has_array |= a.name == "skin_distance";
  CHECK(has_array);
  const auto inp = std::dynamic_pointer_cast<const Mesh>(test::builtin_registry().reader_for("mesh", dir / "out/mesh.inp")->read(dir / "out/mesh.inp", {}));
  CHECK(inp->node_sets.at("skin") == skin);
  double count = -1;
  for (const auto& n : report.nodes)
    for (const auto& num : n.numbers)
      if (n.id == "error" && num.name == "stats.count") count = num.value;
  CHECK(count == static_cast<double>(skin.size()));
}
