#include "nodes/eval/register_eval.h"

#include "framework/registry.h"
#include "nodes/eval/image_similarity.h"

namespace mf {

void register_eval_nodes(Registry& r) { r.add(nodes::eval::image_similarity_node()); }

}  // namespace mf
