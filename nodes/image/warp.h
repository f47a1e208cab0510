// image.warp: an image resampled through any transform onto a reference grid.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/transform.h"

namespace mf::nodes::image {

struct WarpIn {
  std::shared_ptr<const Image> image;
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> reference;
};
struct WarpOut { std::shared_ptr<const Image> warped; };
struct WarpParams {
  std::string interpolation = "linear";
  double outside_value = 0.0;
};

WarpOut warp_run(const WarpIn& in, const WarpParams& p, const Context& ctx);
NodeType warp_node();

}  // namespace mf::nodes::image
