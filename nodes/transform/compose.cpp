#include "nodes/transform/compose.h"

namespace mf::nodes::transform {

ComposeOut compose_run(const ComposeIn& in, const ComposeParams&, const Context&) {
  auto t = std::make_shared<Transform>(*in.first);
  t->elements.insert(t->elements.end(), in.second->elements.begin(), in.second->elements.end());
  return {t};
}

NodeType compose_node() {
  return NodeSpec<ComposeIn, ComposeOut, ComposeParams>("transform.compose", 1)
      .doc("T(x) = second(first(x)): a fixed-space point goes through `first`, then `second`.")
      .input("first", &ComposeIn::first, "applied first (to fixed-space points)")
      .input("second", &ComposeIn::second, "applied to first's output")
      .output("transform", &ComposeOut::transform, "the composed chain (elements shared, not copied)")
      .run(&compose_run);
}

}  // namespace mf::nodes::transform
