// The shipped registration graphs, run through the framework on a generated phantom pair.
#include <catch2/catch.hpp>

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
