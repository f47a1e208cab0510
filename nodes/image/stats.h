// image.stats: summary statistics of an image, optionally inside a mask.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::image {

struct StatsIn { std::shared_ptr<const Image> image, mask; };
struct StatsOut { std::shared_ptr<const Scalars> stats; };
struct StatsParams {};

StatsOut stats_run(const StatsIn& in, const StatsParams& p, const Context& ctx);
NodeType stats_node();

}  // namespace mf::nodes::image
