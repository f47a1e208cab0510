// image.smooth: Gaussian smoothing with a physical (mm) width.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct SmoothIn { std::shared_ptr<const Image> image; };
struct SmoothOut { std::shared_ptr<const Image> smoothed; };
struct SmoothParams { double sigma_mm = 1.0; };

SmoothOut smooth_run(const SmoothIn& in, const SmoothParams& p, const Context& ctx);
NodeType smooth_node();

}  // namespace mf::nodes::image
