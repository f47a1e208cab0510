#include "nodes/image/smooth.h"

#include "nodes/image/gaussian.h"

namespace mf::nodes::image {

SmoothOut smooth_run(const SmoothIn& in, const SmoothParams& p, const Context&) {
  return {std::make_shared<Image>(gaussian_blur(*in.image, p.sigma_mm))};
}

NodeType smooth_node() {
  return NodeSpec<SmoothIn, SmoothOut, SmoothParams>("image.smooth", 1)
      .doc("Gaussian smoothing; the width is physical, so anisotropic voxels are smoothed isotropically in mm.")
      .input("image", &SmoothIn::image, "image to smooth")
      .output("smoothed", &SmoothOut::smoothed, "smoothed image on the input grid")
      .param("sigma_mm", &SmoothParams::sigma_mm, "mm", in_range(0.0, 100.0), "Gaussian standard deviation; 0 copies the input")
      .run(&smooth_run);
}

}  // namespace mf::nodes::image
