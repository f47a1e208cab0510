#include "nodes/transform/from_field.h"

namespace mf::nodes::transform {

FromFieldOut from_field_run(const FromFieldIn& in, const FromFieldParams&, const Context&) {
  auto t = Transform().prepend(TransformElement::displacement(in.field));
  t->domain = in.field->grid;
  return {t};
}

NodeType from_field_node() {
  return NodeSpec<FromFieldIn, FromFieldOut, FromFieldParams>("transform.from_field", 1)
      .doc("The transform x -> x + u(x) of a dense displacement field (fixed-space points to moving-space points, "
           "as transformix's deformationField), u trilinear and zero outside the field's grid. At the field's own "
           "voxels it is exact, so warping onto that grid with it equals warping with the transform the field was "
           "sampled from, for the cost of one lookup per voxel.")
      .input("field", &FromFieldIn::field, "displacement field, world mm")
      .output("transform", &FromFieldOut::transform, "one dense-field element; its domain is the field's grid")
      .run(&from_field_run);
}

}  // namespace mf::nodes::transform
