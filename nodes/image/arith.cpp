#include "nodes/image/arith.h"

#include <algorithm>
#include <cmath>

namespace mf::nodes::image {


ArithOut arith_run(const ArithIn& in, const ArithParams& p, const Context&) {
  const Image& a = *in.a;
  if (in.b) require_same_grid(in.b->grid, a.grid, "input 'b'", "input 'a'");
  auto out = std::make_shared<Image>(a.grid);
  const float c = static_cast<float>(p.constant);
  const float* pb = in.b ? in.b->data.data() : nullptr;
  // The op is resolved to a lambda once, so the voxel loop has no branch or call on it.
  auto run_with = [&](auto f) {
    parallel_for(0, static_cast<std::int64_t>(a.data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t v = lo; v < hi; ++v) out->data[v] = f(a.data[v], pb ? pb[v] : c);
    });
  };
  const auto& op = p.op;
  if (op == "add") run_with([](float x, float y) { return x + y; });
  else if (op == "subtract") run_with([](float x, float y) { return x - y; });
  else if (op == "multiply") run_with([](float x, float y) { return x * y; });
  else if (op == "abs_diff") run_with([](float x, float y) { return std::abs(x - y); });
  else if (op == "divide") run_with([](float x, float y) { return y == 0 ? 0.0f : x / y; });
  else if (op == "min") run_with([](float x, float y) { return std::min(x, y); });
  else if (op == "max") run_with([](float x, float y) { return std::max(x, y); });
  else throw Error("unknown op '" + op + "'", "use one of add, subtract, multiply, divide, abs_diff, min, max");
  return {out};
}

NodeType arith_node() {
  return NodeSpec<ArithIn, ArithOut, ArithParams>("image.arith", 1)
      .doc("Voxel-wise a (op) b, where b is a second image on the same grid or, when not connected, a constant. "
           "Division by zero gives 0.")
      .input("a", &ArithIn::a, "first operand")
      .optional_input("b", &ArithIn::b, "second operand on the same grid (default: the constant)")
      .output("result", &ArithOut::result, "result on a's grid")
      .choice("op", &ArithParams::op, {"add", "subtract", "multiply", "divide", "abs_diff", "min", "max"},
              "the operation")
      .param("constant", &ArithParams::constant, "intensity", any_value(), "value of b when b is not connected")
      .run(&arith_run);
}

}  // namespace mf::nodes::image
