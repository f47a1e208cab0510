// transform.compose: one transform after another, as one chain.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/transform.h"

namespace mf::nodes::transform {

struct ComposeIn { std::shared_ptr<const Transform> first, second; };
struct ComposeOut { std::shared_ptr<const Transform> transform; };
struct ComposeParams {};

ComposeOut compose_run(const ComposeIn& in, const ComposeParams& p, const Context& ctx);
NodeType compose_node();

}  // namespace mf::nodes::transform
