// transform.from_field: a dense displacement field (ours, transformix's deformationField, ANTs' warp) as a
// transform, so it can warp images and mesh nodes like any registration result.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/transform.h"

namespace mf::nodes::transform {

struct FromFieldIn { std::shared_ptr<const Field> field; };
struct FromFieldOut { std::shared_ptr<const Transform> transform; };
struct FromFieldParams {};

FromFieldOut from_field_run(const FromFieldIn& in, const FromFieldParams& p, const Context& ctx);
NodeType from_field_node();

}  // namespace mf::nodes::transform
