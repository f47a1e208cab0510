#include "nodes/denoise/bias_correct.h"

#include "nodes/denoise/rician.h"

namespace mf::nodes::denoise {

BiasCorrectOut bias_correct_run(const BiasCorrectIn& in, const BiasCorrectParams& p, const Context&) {
  return {std::make_shared<Image>(bias_correct(*in.image, p.noise_sigma))};
}

NodeType bias_correct_node() {
  return NodeSpec<BiasCorrectIn, BiasCorrectOut, BiasCorrectParams>("denoise.bias_correct", 1)
      .doc("Rician bias removal sqrt(max(I^2 - 2 sigma^2, 0)) (thesis eq. 3.16, clamped where the thesis takes "
           "|.|, which would invent a bright background: docs/denoising.md); noise_sigma = 0 passes the image through.")
      .input("image", &BiasCorrectIn::image, "biased magnitude image (e.g. after diffusion)")
      .output("corrected", &BiasCorrectOut::corrected, "bias-corrected image")
      .param("noise_sigma", &BiasCorrectParams::noise_sigma, "intensity", at_least(0.0),
             "Rician noise sd (bind it to the noise estimate)")
      .run(&bias_correct_run);
}

}  // namespace mf::nodes::denoise
