// graphs/face_mr_mono.yaml on generated data: it runs end to end, and a changed atlas mesh reruns only the
// mesh nodes (issue 11, "incremental reruns").
#include <catch2/catch.hpp>

#include <filesystem>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/image/phantom.h"
#include "tests/graph_support.h"
#include "tests/io/io_test_util.h"
#include "nodes/mesh/boundary.h"
#include "tests/mesh/surface_fixtures.h"

using namespace mf;
namespace fs = std::filesystem;

TEST_CASE("face_mr_mono morphs an atlas mesh onto a phantom patient, and a moved atlas node reruns only the mesh nodes", "[mesh][graphs]") {
  test::TempDir dir;
  nodes::image::PhantomParams p;
  p.dims = {40, 40, 40};
  p.spacing_mm = 3;
  p.deform_mm = 5;
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "atlas.mfv");
  p.deform_mm = 0;
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "patient.mfv");
  Mesh mesh = *test::hex_block({6, 6, 6}, 8, {-24, -24, -24});  // a 48 mm block inside the 117 mm phantom
  mesh.node_sets["skin"] = nodes::mesh::boundary_nodes(mesh);
  test::write_value(mesh, dir / "atlas_mesh.vtu");

  Overrides o;
  o.inputs = {{"atlas_image", (dir / "atlas.mfv").string()}, {"patient_image", (dir / "patient.mfv").string()},
              {"atlas_mesh", (dir / "atlas_mesh.vtu").string()}};
  for (const char* out : {"patient_mesh", "patient_mesh_inp", "patient_mesh_feb", "jr_before_repair", "jr_after_repair"})
    o.outputs[out] = (dir / "out" / out).string() + (std::string(out) == "patient_mesh_inp" ? ".inp"
                                                      : std::string(out) == "patient_mesh_feb" ? ".feb"
                                                      : std::string(out) == "patient_mesh"     ? ".vtu"
                                                                                               : ".csv");
  o.set = {{"register.ffd1.spacing_mm", "30"}, {"register.ffd2.spacing_mm", "15"}, {"register.ffd3.spacing_mm", "7.5"},
           {"patient_skin.threshold", "10"}};
  const fs::path graph = fs::path(MF_SOURCE_DIR) / "graphs/face_mr_mono.yaml";
  Cache cache(dir / "cache");
  const auto first = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, o), cache, {});
  REQUIRE(first.ok());
  for (const auto& n : first.nodes) CHECK(status_name(n.status) == std::string("ran"));
  CHECK(fs::exists(dir / "out/patient_mesh.vtu"));
  CHECK(fs::exists(dir / "out/patient_mesh_inp.inp"));
  CHECK(fs::exists(dir / "out/patient_mesh_feb.feb"));

  // The atlas mesh changes (two interior nodes move): registration and the patient's skin are reused.
  mesh.points[100][0] += 0.3;
  mesh.points[200][2] -= 0.3;
  test::write_value(mesh, dir / "atlas_mesh.vtu");
  const auto second = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, o), cache, {});
  REQUIRE(second.ok());
  std::size_t cached = 0;
  for (const auto& n : second.nodes) {
    const bool mesh_node = n.id == "warp" || n.id == "quality" || n.id == "repair" || n.id == "final_quality" || n.id == "skin_error";
    INFO(n.id);
    CHECK(status_name(n.status) == std::string(mesh_node ? "ran" : "cached"));
    cached += !mesh_node;
  }
  CHECK(cached >= 10);  // the registration subgraph's nodes and the skin isosurface
  CHECK(test::status_of(second, "register/ffd3") == "cached");
}

TEST_CASE("face_ct_to_mr denoises a noisy phantom patient, registers it by NMI and morphs the atlas mesh", "[mesh][graphs]") {
  test::TempDir dir;
  nodes::image::PhantomParams p;
  p.dims = {40, 40, 40};
  p.spacing_mm = 3;
  p.deform_mm = 5;
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "atlas.mfv");
  p.deform_mm = 0;
  p.noise_sd = 4;  // the MR side: the denoising chain needs noise to estimate
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "patient.mfv");
  Mesh mesh = *test::hex_block({6, 6, 6}, 8, {-24, -24, -24});
  mesh.node_sets["skin"] = nodes::mesh::boundary_nodes(mesh);
  mesh.node_sets["bone"] = {0};
  test::write_value(mesh, dir / "atlas_mesh.vtu");

  Overrides o;
  o.inputs = {{"atlas_image", (dir / "atlas.mfv").string()}, {"patient_image", (dir / "patient.mfv").string()},
              {"atlas_mesh", (dir / "atlas_mesh.vtu").string()}};
  o.outputs = {{"patient_mesh", (dir / "out/p.vtu").string()}, {"patient_mesh_inp", (dir / "out/p.inp").string()},
               {"patient_mesh_feb", (dir / "out/p.feb").string()}, {"jr_before_repair", (dir / "out/a.csv").string()},
               {"jr_after_repair", (dir / "out/b.csv").string()}};
  o.set = {{"register.ffd1.spacing_mm", "40"}, {"register.ffd2.spacing_mm", "20"}, {"register.ffd3.spacing_mm", "10"},
           {"patient_skin.threshold", "10"}};
  Cache cache(dir / "cache");
  const auto report = run_pipeline(test::builtin_registry(),
                                   load_pipeline(test::builtin_registry(), fs::path(MF_SOURCE_DIR) / "graphs/face_ct_to_mr.yaml", o), cache, {});
  REQUIRE(report.ok());
  CHECK(test::status_of(report, "denoise/median") == "ran");
  CHECK(test::status_of(report, "register/ffd3") == "ran");
  CHECK(fs::exists(dir / "out/p.feb"));
  for (const auto& n : report.nodes)
    for (const auto& num : n.numbers)
      if (n.id == "final_quality" && num.name == "stats.invalid") CHECK(num.value == 0);
}
