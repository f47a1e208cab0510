// Evaluation nodes: full-reference image quality.
#pragma once

namespace mf {
class Registry;
/// Registers eval.*.
void register_eval_nodes(Registry& registry);
}  // namespace mf
