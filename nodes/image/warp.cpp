#include "nodes/image/warp.h"

#include "nodes/image/interpolate.h"

namespace mf::nodes::image {

WarpOut warp_run(const WarpIn& in, const WarpParams& p, const Context&) {
  const Grid& target = in.reference ? in.reference->grid : in.image->grid;
  return {std::make_shared<Image>(warp_image(*in.image, target, *in.transform, interpolation_from_name(p.interpolation),
                                             static_cast<float>(p.outside_value)))};
}

NodeType warp_node() {
  return NodeSpec<WarpIn, WarpOut, WarpParams>("image.warp", 2)
      .doc("Resamples an image at T(x) for every voxel x of the reference grid (the transform maps reference "
           "points to image points, as registration's transforms do).")
      .input("image", &WarpIn::image, "image to resample (the moving image)")
      .input("transform", &WarpIn::transform, "maps reference-grid points to image points")
      .optional_input("reference", &WarpIn::reference, "grid of the result (default: the image's own grid)")
      .output("warped", &WarpOut::warped, "the image on the reference grid")
      .choice("interpolation", &WarpParams::interpolation, {"linear", "cubic"},
              "trilinear, or cubic B-spline (interpolating; may overshoot at sharp edges)")
      .param("outside_value", &WarpParams::outside_value, "intensity", any_value(),
             "value where T(x) falls outside the image")
      .run(&warp_run);
}

}  // namespace mf::nodes::image
