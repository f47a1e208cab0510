// nodes/image/arith.cpp: every op, the constant operand, division by zero and the grid check.
#include "nodes/image/arith.h"

#include <catch2/catch.hpp>

namespace mf::nodes::image {
namespace {

std::shared_ptr<Image> image_of(std::vector<float> values, std::array<std::int64_t, 3> dims) {
  Grid g;
  g.dims = dims;
  auto img = std::make_shared<Image>(g);
  img->data = std::move(values);
  return img;
}

std::vector<float> apply(const std::string& op, std::shared_ptr<const Image> a, std::shared_ptr<const Image> b,
                         double constant = 0) {
  ArithParams p;
  p.op = op;
  p.constant = constant;
  return arith_run({a, b}, p, null_context()).result->data;
}

}  // namespace

TEST_CASE("each op combines two images voxel by voxel", "[arith]") {
  auto a = image_of({1, -2, 3.5f, 0}, {2, 2, 1});
  auto b = image_of({4, 2, -0.5f, 0}, {2, 2, 1});
  CHECK(apply("add", a, b) == std::vector<float>{5, 0, 3, 0});
  CHECK(apply("subtract", a, b) == std::vector<float>{-3, -4, 4, 0});
  CHECK(apply("multiply", a, b) == std::vector<float>{4, -4, -1.75f, 0});
  CHECK(apply("divide", a, b) == std::vector<float>{0.25f, -1, -7, 0});
  CHECK(apply("abs_diff", a, b) == std::vector<float>{3, 4, 4, 0});
  CHECK(apply("min", a, b) == std::vector<float>{1, -2, -0.5f, 0});
  CHECK(apply("max", a, b) == std::vector<float>{4, 2, 3.5f, 0});
}

TEST_CASE("without b the constant is the second operand and is ignored when b is connected", "[arith]") {
  auto a = image_of({1, 2, 3, 4}, {4, 1, 1});
  CHECK(apply("add", a, nullptr, 10) == std::vector<float>{11, 12, 13, 14});
  CHECK(apply("divide", a, nullptr, 2) == std::vector<float>{0.5f, 1, 1.5f, 2});
  CHECK(apply("max", a, nullptr, 2.5) == std::vector<float>{2.5f, 2.5f, 3, 4});
  auto b = image_of({1, 1, 1, 1}, {4, 1, 1});
  CHECK(apply("add", a, b, 10) == apply("add", a, b, -3));
}

TEST_CASE("division by zero gives zero", "[arith]") {
  auto a = image_of({1, -1, 0}, {3, 1, 1});
  CHECK(apply("divide", a, image_of({0, 0, 0}, {3, 1, 1})) == std::vector<float>{0, 0, 0});
  CHECK(apply("divide", a, nullptr, 0) == std::vector<float>{0, 0, 0});
}

TEST_CASE("the result is on a's grid", "[arith]") {
  auto a = image_of({1, 2}, {2, 1, 1});
  a->grid.spacing = {0.5, 2, 3};
  a->grid.origin = {1, 2, 3};
  ArithParams p;
  p.op = "add";
  CHECK(arith_run({a, nullptr}, p, null_context()).result->grid.same_geometry(a->grid, 0));
}

TEST_CASE("images on different grids are refused naming both grids", "[arith]") {
  auto a = image_of(std::vector<float>(8, 1), {2, 2, 2});
  auto b = image_of(std::vector<float>(4, 1), {2, 2, 1});
  try {
    apply("add", a, b);
    FAIL("added images on different grids");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "input 'b' (2x2x1 @ 1x1x1 mm) is not on the grid of input 'a' (2x2x2 @ 1x1x1 mm): the dims differ");
    CHECK(e.help() == "resample input 'b' onto the grid of input 'a', or connect inputs that share one grid");
  }
  auto shifted = image_of(std::vector<float>(8, 1), {2, 2, 2});
  shifted->grid.origin = {0, 0, 0.5};
  CHECK_THROWS_AS(apply("add", a, shifted), Error);
  auto nearly = image_of(std::vector<float>(8, 1), {2, 2, 2});
  nearly->grid.origin = {0, 0, 1e-6};  // within the tolerance of 1e-4 mm
  CHECK(apply("add", a, nearly) == std::vector<float>(8, 2));
}

TEST_CASE("an unknown op is refused with the list of ops", "[arith]") {
  auto a = image_of({1}, {1, 1, 1});
  try {
    apply("pow", a, nullptr);
    FAIL("ran an unknown op");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "unknown op 'pow'");
    CHECK(e.help() == "use one of add, subtract, multiply, divide, abs_diff, min, max");
  }
}

TEST_CASE("the arith node's op choices match the ops it runs", "[arith]") {
  const NodeType t = arith_node();
  CHECK(t.id == "image.arith");
  REQUIRE(t.params.size() == 2);
  auto a = image_of({6, 3}, {2, 1, 1});
  for (const auto& op : t.params[0].choices) CHECK_NOTHROW(apply(op, a, nullptr, 2));
  CHECK(t.inputs.at(1).required == false);
}

}  // namespace mf::nodes::image
