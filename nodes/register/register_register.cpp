#include "nodes/register/register_register.h"

#include "framework/registry.h"
#include "nodes/register/affine.h"
#include "nodes/register/elastix.h"
#include "nodes/register/ffd_level.h"

namespace mf {

void register_registration_nodes(Registry& r) {
  r.add(nodes::registration::affine_node());
  r.add(nodes::registration::ffd_level_node());
  r.add(nodes::registration::elastix_node());
}

}  // namespace mf
