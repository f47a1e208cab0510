#include "nodes/transform/to_field.h"

#include "nodes/types/sampling.h"

namespace mf::nodes::transform {

ToFieldOut to_field_run(const ToFieldIn& in, const ToFieldParams& p, const Context&) {
  return {std::make_shared<Field>(sampled_field(*in.transform, in.reference->grid, p.sample_spacing_mm))};
}

NodeType to_field_node() {
  return NodeSpec<ToFieldIn, ToFieldOut, ToFieldParams>("transform.to_field", 4)
      .doc("The displacement u(x) = T(x) - x at every voxel of the reference grid, world mm (T maps a "
           "fixed-space point to its moving-space point, as transformix's deformation field).")
      .input("transform", &ToFieldIn::transform, "transform to sample")
      .input("reference", &ToFieldIn::reference, "image whose grid the field is sampled on (the fixed image)")
      .output("field", &ToFieldOut::field, "displacement field on the reference grid")
      .param("sample_spacing_mm", &ToFieldParams::sample_spacing_mm, "mm", in_range(0.0, 100.0),
             "0: the transform exactly at every voxel; else exactly on a grid this coarse over the same extent, "
             "trilinear between (a third of the finest control spacing loses < 0.05 mm and saves most of the time)")
      .run(&to_field_run);
}

}  // namespace mf::nodes::transform
