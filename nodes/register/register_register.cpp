#include "nodes/register/register_register.h"

#include "framework/registry.h"
#include "nodes/register/affine.h"

namespace mf {

void register_registration_nodes(Registry& r) { r.add(nodes::registration::affine_node()); }

}  // namespace mf
