#include "nodes/denoise/synthetic_model.h"

#include "nodes/denoise/rician.h"

namespace mf::nodes::denoise {

SyntheticModelOut synthetic_model_run(const SyntheticModelIn& in, const SyntheticModelParams& p, const Context&) {
  return {std::make_shared<Image>(add_rician_noise(*in.image, p.sigma, static_cast<std::uint64_t>(p.seed), p.phase_rad))};
}

NodeType synthetic_model_node() {
  return NodeSpec<SyntheticModelIn, SyntheticModelOut, SyntheticModelParams>("denoise.synthetic_model", 1)
      .doc("Rician noise on a noise-free image: I = sqrt((A cos t + n1)^2 + (A sin t + n2)^2), n1, n2 ~ N(0, sigma^2) "
           "(thesis eqs. 3.13-3.15). The noise at each voxel depends only on the seed and the voxel index, so a "
           "seed always gives the same image, whatever the thread count.")
      .input("image", &SyntheticModelIn::image, "noise-free image A, e.g. the FCM pseudo ground truth")
      .output("noisy", &SyntheticModelOut::noisy, "Rician-noisy magnitude image on the same grid")
      .param("sigma", &SyntheticModelParams::sigma, "intensity", at_least(0.0), "noise sd per channel")
      .param("seed", &SyntheticModelParams::seed, "", any_value(), "noise seed")
      .param("phase_rad", &SyntheticModelParams::phase_rad, "rad", any_value(), "signal phase theta")
      .run(&synthetic_model_run);
}

}  // namespace mf::nodes::denoise
