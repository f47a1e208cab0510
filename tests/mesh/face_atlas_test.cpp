// graphs/atlas/face_atlas.yaml on the real face model and colin27 (skips without ../shared/data).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/types/mesh.h"
#include "tests/graph_support.h"
#include "tests/io/io_test_util.h"

using namespace mf;
namespace fs = std::filesystem;

namespace {


std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

double scalar(const RunReport& r, const std::string& node, const std::string& name) {
  for (const auto& n : r.nodes)
    if (n.id == node)
      for (const auto& num : n.numbers)
        if (num.name == name) return num.value;
  FAIL("no scalar " << node << " " << name);
  return 0;
}

}  // namespace

TEST_CASE("the face atlas graph places, refines and repairs the face model on colin27", "[mesh][atlas][real]") {
  const fs::path data = fs::path(MF_SHARED_DATA);
  if (!fs::exists(data / "mesh/face.node") || !fs::exists(data / "mr/colin27_t1.nii.gz")) {
    WARN("skipped: " << data << " has no mesh/face.node or mr/colin27_t1.nii.gz");
    return;
  }
  test::TempDir dir;
  Overrides o;
  o.inputs = {{"atlas_image", (data / "mr/colin27_t1.nii.gz").string()}, {"raw_mesh", (data / "mesh/face.node").string()}};
  o.outputs = {{"atlas_mesh", (dir / "atlas.vtu").string()}, {"skin", (dir / "skin.vtp").string()},
               {"surface_errors", (dir / "errors.csv").string()}, {"jr_table", (dir / "jr.csv").string()}};
  Cache cache(dir / "cache");
  const auto report = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), fs::path(MF_SOURCE_DIR) / "graphs/atlas/face_atlas.yaml", o), cache, {});
  REQUIRE(report.ok());

  // Refinement: the skin nodes end much closer to the skin than the alignment left them (thesis Table 5.1:
  // 0.5 -> 0.1 mm on the model's own image; colin27 is another head, so more is left).
  const double before = scalar(report, "refine", "stats.skin_mean_before"), after = scalar(report, "refine", "stats.skin_mean_after");
  INFO("skin error " << before << " -> " << after << " mm");
  CHECK(scalar(report, "skin", "stats.nodes") > 300);
  CHECK(after < 0.5 * before);
  CHECK(after < 0.3);
  // Repair leaves no invalid or poor element, and every JR bin stays within 2 points of the raw model's
  // (0 / 6.69 / 17.75 / 36.68 / 34.15 / 4.73 %).
  CHECK(scalar(report, "quality", "stats.invalid") == 0);
  CHECK(scalar(report, "quality", "stats.poor") == 0);
  const auto jr = read_csv(dir / "jr.csv");
  REQUIRE(jr.size() == 7);
  const double raw[6] = {0, 6.69, 17.75, 36.68, 34.15, 4.73};
  for (int b = 0; b < 6; ++b) CHECK(std::stod(jr[b + 1][2]) == Approx(raw[b]).margin(2.0));
  const auto errors = read_csv(dir / "errors.csv");
  REQUIRE(errors.size() == 2);
  CHECK(errors[1][0] == "skin");

  // The atlas mesh: millimetres on colin27, with skin and bone node sets.
  const auto mesh = std::dynamic_pointer_cast<const Mesh>(test::builtin_registry().reader_for("mesh", dir / "atlas.vtu")->read(dir / "atlas.vtu", {}));
  REQUIRE(mesh);
  CHECK(mesh->node_sets.count("skin") == 1);
  CHECK(mesh->node_sets.count("bone") == 1);
  CHECK(mesh->points.size() == 8720);
}

TEST_CASE("the CT face atlas graph fits skin and bone nodes to cranium_ct's thresholded surfaces", "[mesh][atlas][real]") {
  const fs::path data = fs::path(MF_SHARED_DATA);
  if (!fs::exists(data / "mesh/face.node") || !fs::exists(data / "ct/cranium_ct.nii.gz")) {
    WARN("skipped: " << data << " has no mesh/face.node or ct/cranium_ct.nii.gz");
    return;
  }
  test::TempDir dir;
  Overrides o;
  o.inputs = {{"atlas_image", (data / "ct/cranium_ct.nii.gz").string()}, {"raw_mesh", (data / "mesh/face.node").string()}};
  o.outputs = {{"atlas_mesh", (dir / "atlas.vtu").string()}, {"skin", (dir / "skin.vtp").string()}, {"bone", (dir / "bone.vtp").string()},
               {"surface_errors", (dir / "errors.csv").string()}, {"jr_table", (dir / "jr.csv").string()}};
  Cache cache(dir / "cache");
  const auto report = run_pipeline(test::builtin_registry(),
                                   load_pipeline(test::builtin_registry(), fs::path(MF_SOURCE_DIR) / "graphs/atlas/face_atlas_ct.yaml", o), cache, {});
  REQUIRE(report.ok());
  for (const char* set : {"skin", "bone"}) {
    const double before = scalar(report, "refine", std::string("stats.") + set + "_mean_before");
    const double after = scalar(report, "refine", std::string("stats.") + set + "_mean_after");
    INFO(set << ": " << before << " -> " << after << " mm");
    CHECK(after < 0.5 * before);
    CHECK(after < 0.7);
  }
  CHECK(scalar(report, "bone", "stats.nodes") > 500);
  CHECK(scalar(report, "quality", "stats.invalid") == 0);
  CHECK(read_csv(dir / "errors.csv").size() == 3);
}
