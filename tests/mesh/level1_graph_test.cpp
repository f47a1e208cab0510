// graphs/synthetic_level1.yaml on a small generated atlas and a patient made from it by a known map.
#include <catch2/catch.hpp>

#include <iostream>

#include "framework/cache.h"
#include "framework/graph.h"
#include "level1_test_support.h"
#include "nodes/mesh/deform_known.h"
#include "nodes/mesh/phantom.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;
namespace fs = std::filesystem;

namespace {

void write_value(const Value& value, const std::string& path) {
  level1_registry().writer_for(std::string(value.type_name()), path)->write(value, path);
}

// A 60 mm phantom of 864 hexahedra, and the patient: the phantom rotated, scaled, moved, plus 3 bumps of
// 1.5 mm (the demo's map at three quarters of its size).
void write_case(const Level1Dir& dir, int seed) {
  MeshPhantomParams atlas;
  atlas.cells = 6;
  atlas.layers = 3;
  atlas.radii_mm = {24, 16, 13};
  const auto mesh = mesh_phantom_run({}, atlas, null_context()).mesh;
  DeformKnownParams truth;
  truth.rotation_deg = {4, -3, 6};
  truth.scaling = {1.06, 0.95, 1.03};
  truth.translation_mm = {2, -1.5, 1};
  truth.bumps = 3;
  truth.amplitude_mm = 1.5;
  truth.width_mm = 14;
  truth.seed = seed;
  const auto patient = deform_known_run({mesh}, truth, null_context());
  write_value(*mesh, dir / "atlas_mesh.vtu");
  write_value(*patient.mesh, dir / "truth_mesh.vtu");
  write_value(*patient.surface, dir / "patient_surface.vtp");
}

Overrides level1_overrides(const Level1Dir& dir) {
  Overrides o;
  o.inputs = {{"atlas_mesh", dir / "atlas_mesh.vtu"}, {"truth_mesh", dir / "truth_mesh.vtu"},
              {"patient_surface", dir / "patient_surface.vtp"}};
  for (const char* name : {"patient_mesh", "atlas_image", "patient_image", "warped_patient"})
    o.outputs[name] = dir / (std::string("out/") + name + (std::string(name) == "patient_mesh" ? ".vtu" : ".mha"));
  o.outputs["patient_mesh_inp"] = dir / "out/patient_mesh.inp";
  o.outputs["patient_mesh_feb"] = dir / "out/patient_mesh.feb";
  return o;
}

}  // namespace

TEST_CASE("the level-1 graph morphs a generated atlas onto a known patient within half a millimetre per node", "[mesh][level1][graph]") {
  Level1Dir dir;
  write_case(dir, 1);
  Cache cache(dir.root / "cache");
  const auto report = run_pipeline(level1_registry(),
                                   load_pipeline(level1_registry(), fs::path(MF_SOURCE_DIR) / "graphs/synthetic_level1.yaml",
                                                 level1_overrides(dir)),
                                   cache, {});
  REQUIRE(report.ok());
  const double mean = report_number(report, "node_error", "stats.mean");
  std::cout << "level-1 graph, generated case: node error mean " << mean << ", p95 "
            << report_number(report, "node_error", "stats.p95") << ", max " << report_number(report, "node_error", "stats.max")
            << " mm; surface error mean " << report_number(report, "surface_error", "stats.mean") << " mm\n";
  // measured 0.42 mm mean, 0.80 p95, 0.94 max (the true map moves the nodes 4.3 mm on average); surface 0.09
  CHECK(mean <= 0.5);
  CHECK(report_number(report, "node_error", "stats.count") == 997);
  CHECK(report_number(report, "node_error", "stats.p95") <= 1.0);
  CHECK(report_number(report, "surface_error", "stats.mean") <= 0.15);
  CHECK(report_number(report, "warp", "stats.mean_displacement") > 3);
  CHECK(report_number(report, "folds", "stats.folded_voxels") == 0);
  CHECK(report_number(report, "quality", "stats.invalid") == 0);
  CHECK(report_number(report, "quality", "stats.poor") == 0);
  for (const char* file : {"out/patient_mesh.vtu", "out/patient_mesh.inp", "out/patient_mesh.feb", "out/atlas_image.mha"})
    CHECK(fs::exists(dir / file));

  // a new truth (other bumps, the same atlas) changes the patient's surface: everything from its image
  // on runs again, the atlas image stays cached
  write_case(dir, 2);
  const auto second = run_pipeline(level1_registry(),
                                   load_pipeline(level1_registry(), fs::path(MF_SOURCE_DIR) / "graphs/synthetic_level1.yaml",
                                                 level1_overrides(dir)),
                                   cache, {});
  REQUIRE(second.ok());
  for (const auto& n : second.nodes) {
    INFO(n.id);
    const bool atlas_side = n.id == "atlas" || n.id == "atlas_image" || n.id == "atlas_quality";
    CHECK(status_name(n.status) == std::string(atlas_side ? "cached" : "ran"));
  }
  CHECK(report_number(second, "node_error", "stats.mean") <= 0.5);  // measured 0.22
}
