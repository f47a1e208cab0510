#include "nodes/transform/to_field.h"

namespace mf::nodes::transform {

ToFieldOut to_field_run(const ToFieldIn& in, const ToFieldParams&, const Context&) {
  return {in.transform->to_field(in.reference->grid)};
}

NodeType to_field_node() {
  return NodeSpec<ToFieldIn, ToFieldOut, ToFieldParams>("transform.to_field", 1)
      .doc("The displacement u(x) = T(x) - x at every voxel of the reference grid, world mm (T maps a "
           "fixed-space point to its moving-space point, as transformix's deformation field).")
      .input("transform", &ToFieldIn::transform, "transform to sample (exactly, at every voxel centre)")
      .input("reference", &ToFieldIn::reference, "image whose grid the field is sampled on (the fixed image)")
      .output("field", &ToFieldOut::field, "displacement field on the reference grid")
      .run(&to_field_run);
}

}  // namespace mf::nodes::transform
