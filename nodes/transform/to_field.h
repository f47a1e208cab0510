// transform.to_field: a transform as a dense displacement field on a reference grid (transformix convention).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/transform.h"

namespace mf::nodes::transform {

struct ToFieldIn {
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> reference;
};
struct ToFieldOut { std::shared_ptr<const Field> field; };
struct ToFieldParams {
  double sample_spacing_mm = 0.0;  ///< 0: the chain at every voxel; else on a grid this coarse, interpolated
};

ToFieldOut to_field_run(const ToFieldIn& in, const ToFieldParams& p, const Context& ctx);
NodeType to_field_node();

}  // namespace mf::nodes::transform
