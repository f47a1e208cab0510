#include "nodes/filter/register_filter.h"

#include "framework/registry.h"
#include "nodes/filter/median.h"

namespace mf {

void register_filter_nodes(Registry& r) { r.add(nodes::filter::median_node()); }

}  // namespace mf
