// transform.jacobian: the determinant of a transform's Jacobian on a reference grid, and its folds.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf::nodes::transform {

struct JacobianIn {
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> reference, mask;
};
struct JacobianOut {
  std::shared_ptr<const Image> determinant;
  std::shared_ptr<const Scalars> stats;
};
struct JacobianParams {
  double sample_spacing_mm = 0.0;  ///< 0: exact at every voxel; else exact on a grid this coarse, interpolated
};

JacobianOut jacobian_run(const JacobianIn& in, const JacobianParams& p, const Context& ctx);
NodeType jacobian_node();

}  // namespace mf::nodes::transform
