// Filter nodes: rank filters such as the median.
#pragma once

namespace mf {
class Registry;
/// Registers filter.*.
void register_filter_nodes(Registry& registry);
}  // namespace mf
