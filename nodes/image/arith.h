// image.arith: voxel-wise arithmetic of two images, or of an image and a constant.
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct ArithIn { std::shared_ptr<const Image> a, b; };
struct ArithOut { std::shared_ptr<const Image> result; };
struct ArithParams {
  std::string op = "subtract";
  double constant = 0.0;  ///< used in place of b when b is not connected
};

ArithOut arith_run(const ArithIn& in, const ArithParams& p, const Context& ctx);
NodeType arith_node();

}  // namespace mf::nodes::image
