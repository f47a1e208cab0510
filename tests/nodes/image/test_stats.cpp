// nodes/image/stats.cpp: statistics of a known image, inside a mask, and the mask errors.
#include "nodes/image/stats.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace mf::nodes::image {
namespace {

std::shared_ptr<Image> image_of(std::vector<float> values, std::array<std::int64_t, 3> dims) {
  Grid g;
  g.dims = dims;
  auto img = std::make_shared<Image>(g);
  img->data = std::move(values);
  return img;
}

std::shared_ptr<Image> ramp(std::int64_t n) {
  std::vector<float> v(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) v[i] = static_cast<float>(i + 1);
  return image_of(v, {n, 1, 1});
}

}  // namespace

TEST_CASE("stats of 1..24 are the textbook values", "[stats]") {
  auto img = ramp(24);
  img->grid.dims = {2, 3, 4};
  const auto s = stats_run({img, nullptr}, {}, null_context()).stats;
  CHECK(s->get("mean") == Approx(12.5));
  CHECK(s->get("sd") == Approx(std::sqrt((24.0 * 24.0 - 1) / 12.0)));  // population sd of 1..n
  CHECK(s->get("min") == 1);
  CHECK(s->get("max") == 24);
  CHECK(s->get("voxels") == 24);
  std::vector<std::string> names, units;
  for (const auto& e : s->entries) {
    names.push_back(e.name);
    units.push_back(e.unit);
  }
  CHECK(names == std::vector<std::string>{"mean", "sd", "min", "max", "voxels"});
  CHECK(units == std::vector<std::string>{"intensity", "intensity", "intensity", "intensity", ""});
}

TEST_CASE("a constant image has zero sd", "[stats]") {
  const auto s = stats_run({image_of(std::vector<float>(27, 3.3f), {3, 3, 3}), nullptr}, {}, null_context()).stats;
  CHECK(s->get("sd") == 0);
  CHECK(s->get("mean") == Approx(3.3));
}

TEST_CASE("a mask selects the voxels above 0.5", "[stats]") {
  auto img = ramp(6);
  auto mask = image_of({0, 1, 0.5f, 0.51f, 2, -1}, {6, 1, 1});
  const auto s = stats_run({img, mask}, {}, null_context()).stats;
  CHECK(s->get("voxels") == 3);  // values 2, 4, 5
  CHECK(s->get("mean") == Approx(11.0 / 3));
  CHECK(s->get("min") == 2);
  CHECK(s->get("max") == 5);
}

TEST_CASE("an empty mask is an error that says what counts", "[stats]") {
  try {
    stats_run({ramp(4), image_of({0, 0.5f, -1, 0}, {4, 1, 1})}, {}, null_context());
    FAIL("measured an empty mask");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "the mask selects no voxel");
    CHECK(e.help() == "a mask voxel counts when its value is above 0.5");
  }
}

TEST_CASE("a mask on another grid is refused naming both grids", "[stats]") {
  try {
    stats_run({ramp(4), image_of({1, 1}, {2, 1, 1})}, {}, null_context());
    FAIL("used a mask on another grid");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "input 'mask' (2x1x1 @ 1x1x1 mm) is not on the grid of input 'image' (4x1x1 @ 1x1x1 mm): the dims differ");
    CHECK(e.help() == "resample input 'mask' onto the grid of input 'image', or connect inputs that share one grid");
  }
}

TEST_CASE("the stats node has an optional mask and one scalars output", "[stats]") {
  const NodeType t = stats_node();
  CHECK(t.id == "image.stats");
  REQUIRE(t.inputs.size() == 2);
  CHECK(t.inputs[0].required);
  CHECK_FALSE(t.inputs[1].required);
  CHECK(t.outputs.at(0).type == "scalars");
  CHECK(t.params.empty());
}

}  // namespace mf::nodes::image
