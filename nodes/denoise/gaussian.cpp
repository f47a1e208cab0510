#include "nodes/denoise/gaussian.h"

#include "nodes/image/gaussian.h"

namespace mf::nodes::denoise {

GaussianOut gaussian_run(const GaussianIn& in, const GaussianParams& p, const Context&) {
  return {std::make_shared<Image>(gaussian_blur(*in.image, p.sigma_mm))};
}

NodeType gaussian_node() {
  return NodeSpec<GaussianIn, GaussianOut, GaussianParams>("denoise.gaussian", 1)
      .doc("Gaussian smoothing as a denoiser (the linear baseline: removes noise and blurs edges alike).")
      .input("image", &GaussianIn::image, "noisy image")
      .output("denoised", &GaussianOut::denoised, "smoothed image")
      .param("sigma_mm", &GaussianParams::sigma_mm, "mm", in_range(0.0, 100.0), "Gaussian sd; 0 copies the input")
      .run(&gaussian_run);
}

}  // namespace mf::nodes::denoise
