// image.threshold: a binary mask of the voxels inside an intensity window.
#pragma once
#include <limits>
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct ThresholdIn { std::shared_ptr<const Image> image; };
struct ThresholdOut { std::shared_ptr<const Image> mask; };
struct ThresholdParams {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

ThresholdOut threshold_run(const ThresholdIn& in, const ThresholdParams& p, const Context& ctx);
NodeType threshold_node();

}  // namespace mf::nodes::image
