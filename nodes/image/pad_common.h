// image.pad_common: two images onto one grid that holds both (the thesis pads both before registering).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct PadCommonIn { std::shared_ptr<const Image> a, b; };
struct PadCommonOut { std::shared_ptr<const Image> a, b; };
struct PadCommonParams {
  double margin_mm = 0.0;
  double pad_value = 0.0;
};

/// a's grid (spacing, orientation, voxel lattice) grown to cover b's world extent and a margin.
Grid common_grid(const Grid& a, const Grid& b, double margin_mm);

PadCommonOut pad_common_run(const PadCommonIn& in, const PadCommonParams& p, const Context& ctx);
NodeType pad_common_node();

}  // namespace mf::nodes::image
