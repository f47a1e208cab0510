#include "nodes/types/register_types.h"

#include "framework/registry.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf {

void register_types(Registry& r) {
  r.add_type({Image::kTypeName, "float32 scalar volume on a voxel grid (world mm, RAS)", &Image::decode});
  r.add_type({Field::kTypeName, "3-component float32 displacement field, T(x) = x + u(x), world mm", &Field::decode});
  r.add_type({Transform::kTypeName, "chain of affine, dense displacement-field and cubic B-spline elements, fixed -> moving", &Transform::decode});
  r.add_type({Mesh::kTypeName, "finite-element mesh: hex/wedge/tet (VTK order), node/element sets, data arrays", &Mesh::decode});
  r.add_type({Surface::kTypeName, "triangle surface, world mm", &Surface::decode});
  r.add_type({Scalars::kTypeName, "named numbers with units", &Scalars::decode});
  r.add_type({Table::kTypeName, "table of text cells with a header", &Table::decode});
  for (const auto& [name, info] : r.types()) add_native_format(r, name);
}

}  // namespace mf
