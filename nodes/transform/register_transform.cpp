#include "nodes/transform/register_transform.h"

#include "framework/registry.h"
#include "nodes/transform/compose.h"
#include "nodes/transform/from_field.h"
#include "nodes/transform/jacobian.h"
#include "nodes/transform/to_field.h"

namespace mf {

void register_transform_nodes(Registry& r) {
  r.add(nodes::transform::to_field_node());
  r.add(nodes::transform::jacobian_node());
  r.add(nodes::transform::compose_node());
  r.add(nodes::transform::from_field_node());
}

}  // namespace mf
