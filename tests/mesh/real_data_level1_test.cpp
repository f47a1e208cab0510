// graphs/synthetic_level1_tongue.yaml on the shared ArtiSynth tongue model (../shared/data/mesh); skips when absent.
#include <catch2/catch.hpp>

#include <iostream>

#include "framework/cache.h"
#include "framework/graph.h"
#include "level1_test_support.h"

using namespace mf;
using namespace mf::test;
namespace fs = std::filesystem;

TEST_CASE("the level-1 routine morphs the tongue onto its known deformation within the issue's 0.5 mm mean node error", "[mesh][level1][shared]") {
  const fs::path tongue = fs::path(MF_SHARED_DATA) / "mesh" / "tongue.node";
  if (!fs::exists(tongue)) {
    WARN("skipped: " << tongue << " absent");
    return;
  }
  Level1Dir dir;
  Overrides o;
  o.inputs = {{"atlas_mesh", tongue.string()}};  // read in metres: the graph's input options say so
  for (const char* name : {"patient_surface", "truth_mesh", "patient_mesh"})
    o.outputs[name] = dir / (std::string(name) + (std::string(name) == "patient_surface" ? ".vtp" : ".vtu"));
  o.outputs["patient_mesh_inp"] = dir / "patient_mesh.inp";
  o.outputs["patient_mesh_feb"] = dir / "patient_mesh.feb";
  Cache cache(dir.root / "cache");
  const auto report = run_pipeline(
      level1_registry(), load_pipeline(level1_registry(), fs::path(MF_SOURCE_DIR) / "graphs/synthetic_level1_tongue.yaml", o),
      cache, {});
  REQUIRE(report.ok());
  const auto n = [&](const std::string& id, const std::string& name) { return report_number(report, "level1/" + id, name); };
  std::cout << "tongue level 1: node error mean " << n("node_error", "stats.mean") << ", p95 " << n("node_error", "stats.p95")
            << ", max " << n("node_error", "stats.max") << " mm; surface error mean " << n("surface_error", "stats.mean")
            << " mm; JR < 0.03 " << n("warped_quality", "stats.poor") << " before repair, " << n("quality", "stats.poor")
            << " after\n";
  CHECK(n("node_error", "stats.count") == 946);
  // measured: mean 0.479, p95 0.879, max 1.234 mm (the true map moves the nodes 5.0 mm on average); surface
  // 0.118 mm; the atlas has 12 elements of JR < 0.03, the warped mesh 11, none after repair
  CHECK(n("node_error", "stats.mean") <= 0.5);
  CHECK(n("node_error", "stats.p95") <= 1.0);
  CHECK(n("surface_error", "stats.mean") <= 0.2);
  CHECK(n("warp", "stats.mean_displacement") > 4);
  CHECK(n("quality", "stats.invalid") == 0);
  CHECK(n("quality", "stats.poor") == 0);
  CHECK(n("repair", "stats.regions_unfixed") == 0);
}
