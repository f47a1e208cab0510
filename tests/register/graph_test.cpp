// The shipped registration graphs, run through the framework on a generated phantom pair.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/image/phantom.h"
#include "tests/graph_support.h"
#include "tests/io/io_test_util.h"

using namespace mf;
namespace fs = std::filesystem;

namespace {

// A known-field pair as .mfv files: fixed is the phantom deformed by a smooth field, moving the original.
void write_phantom_pair(const test::TempDir& dir) {
  nodes::image::PhantomParams p;
  p.dims = {40, 40, 40};
  p.spacing_mm = 3;
  p.deform_mm = 5;
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "fixed.mfv");
  p.deform_mm = 0;
  test::write_value(*nodes::image::phantom_run({}, p, null_context()).image, dir / "moving.mfv");
}

Overrides overrides(const test::TempDir& dir, double ffd3_lambda) {
  Overrides o;
  o.inputs = {{"fixed", (dir / "fixed.mfv").string()}, {"moving", (dir / "moving.mfv").string()}};
  o.outputs = {{"field", (dir / "out/field.mfv").string()}, {"warped", (dir / "out/warped.mfv").string()},
               {"transform", (dir / "out/transform.mfv").string()}};
  // A 117 mm phantom: control spacings 30, 15 and 7.5 mm.
  o.set = {{"ffd1.spacing_mm", "30"}, {"ffd2.spacing_mm", "15"}, {"ffd3.spacing_mm", "7.5"},
           {"ffd3.lambda", std::to_string(ffd3_lambda)}};
  return o;
}

}  // namespace

TEST_CASE("register_mono runs on a phantom pair, and a new lambda for the third level reruns only that level and what follows") {
  test::TempDir dir;
  write_phantom_pair(dir);
  Cache cache(dir / "cache");
  const fs::path graph = fs::path(MF_SOURCE_DIR) / "graphs/register_mono.yaml";
  const auto first = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, overrides(dir, 200)), cache, {});
  REQUIRE(first.ok());
  CHECK(fs::exists(dir / "out/field.mfv"));
  for (const auto& n : first.nodes)
    for (const auto& num : n.numbers)
      if (n.id == "folds" && num.name == "stats.folded_voxels") CHECK(num.value == 0);
  for (const auto& n : first.nodes) CHECK(status_name(n.status) == std::string("ran"));

  const auto changed = load_pipeline(test::builtin_registry(), graph, overrides(dir, 50));
  std::map<std::string, std::string> planned;
  for (const auto& line : plan_pipeline(test::builtin_registry(), changed, cache)) planned[line.id] = line.status;
  for (const char* id : {"match", "affine", "ffd1", "ffd2"}) CHECK(planned[id] == "cached");
  CHECK(planned["ffd3"] == "run");

  const auto second = run_pipeline(test::builtin_registry(), changed, cache, {});
  REQUIRE(second.ok());
  for (const char* id : {"match", "affine", "ffd1", "ffd2"}) CHECK(test::status_of(second, id) == "cached");
  for (const char* id : {"ffd3", "field", "warp", "folds"}) CHECK(test::status_of(second, id) == "ran");
}

TEST_CASE("register_mono takes an optional fixed_mask: given, the affine and the B-spline levels use it") {
  test::TempDir dir;
  write_phantom_pair(dir);
  Cache cache(dir / "cache");
  const fs::path graph = fs::path(MF_SOURCE_DIR) / "graphs/register_mono.yaml";
  const auto unmasked = load_pipeline(test::builtin_registry(), graph, overrides(dir, 200));
  REQUIRE(run_pipeline(test::builtin_registry(), unmasked, cache, {}).ok());

  // The foreground of the fixed phantom: its voxels above a tenth of the brightest.
  nodes::image::PhantomParams p;
  p.dims = {40, 40, 40};
  p.spacing_mm = 3;
  p.deform_mm = 5;
  Image m = *nodes::image::phantom_run({}, p, null_context()).image;
  const float top = *std::max_element(m.data.begin(), m.data.end());
  for (auto& v : m.data) v = v > 0.1f * top ? 1.0f : 0.0f;
  test::write_value(m, dir / "mask.mfv");
  auto o = overrides(dir, 200);
  o.inputs["fixed_mask"] = (dir / "mask.mfv").string();
  const auto masked = load_pipeline(test::builtin_registry(), graph, o);
  std::map<std::string, std::string> planned;
  for (const auto& line : plan_pipeline(test::builtin_registry(), masked, cache)) planned[line.id] = line.status;
  CHECK(planned["match"] == "cached");
  CHECK(planned["affine"] == "run");  // the levels after it: "maybe", their keys wait for its output
  const auto run = run_pipeline(test::builtin_registry(), masked, cache, {});
  REQUIRE(run.ok());
  for (const char* id : {"affine", "ffd1", "ffd2", "ffd3"}) CHECK(test::status_of(run, id) == "ran");

  // An empty mask is refused by the first node that reads it, with the fix.
  for (auto& v : m.data) v = 0;
  test::write_value(m, dir / "empty.mfv");
  o.inputs["fixed_mask"] = (dir / "empty.mfv").string();
  const auto empty = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, o), cache, {});
  CHECK_FALSE(empty.ok());
  CHECK(test::status_of(empty, "affine") == "failed");
  for (const auto& n : empty.nodes)
    if (n.id == "affine") CHECK(n.error.find("the fixed mask is empty") != std::string::npos);
}

TEST_CASE("register_mono_fine runs on a phantom pair, and a new lambda for its fourth level reruns only that level and what follows") {
  test::TempDir dir;
  write_phantom_pair(dir);
  Cache cache(dir / "cache");
  const fs::path graph = fs::path(MF_SOURCE_DIR) / "graphs/register_mono_fine.yaml";
  auto fine_overrides = [&](const char* ffd4_lambda) {
    auto o = overrides(dir, 200);
    o.set.push_back({"ffd4.spacing_mm", "3.75"});  // half the phantom's ffd3 spacing, as 3.125 is of 6.25
    o.set.push_back({"ffd4.working_spacing_mm", "3"});
    o.set.push_back({"ffd4.lambda", ffd4_lambda});
    return o;
  };
  REQUIRE(run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, fine_overrides("20")), cache, {}).ok());
  const auto fine = run_pipeline(test::builtin_registry(), load_pipeline(test::builtin_registry(), graph, fine_overrides("40")), cache, {});
  REQUIRE(fine.ok());
  for (const char* id : {"match", "affine", "ffd1", "ffd2", "ffd3"}) CHECK(test::status_of(fine, id) == "cached");
  for (const char* id : {"ffd4", "field", "warp", "folds"}) CHECK(test::status_of(fine, id) == "ran");
  bool counted = false;
  for (const auto& n : fine.nodes)
    for (const auto& num : n.numbers)
      if (n.id == "folds" && num.name == "stats.folded_voxels") {
        CHECK(num.value == 0);
        counted = true;
      }
  CHECK(counted);
}
