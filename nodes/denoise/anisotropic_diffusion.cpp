#include "nodes/denoise/anisotropic_diffusion.h"

#include <cstdio>

#include "nodes/denoise/diffusion_spec.h"

namespace mf::nodes::denoise {

AnisotropicDiffusionOut anisotropic_diffusion_run(const AnisotropicDiffusionIn& in, const AnisotropicDiffusionParams& p,
                                                  const Context& ctx) {
  DiffusionStats st;
  Image out = diffuse(*in.image, p, ctx, &st);
  char line[128];
  std::snprintf(line, sizeof line, "diffusion: %d iterations to t = %.4g mm^2%s", st.iterations, st.time,
                st.converged ? " (converged)" : " (stopped at max_time_mm2 or max_iterations)");
  ctx.log(line);
  return {std::make_shared<Image>(std::move(out))};
}

NodeType anisotropic_diffusion_node() {
  auto spec = NodeSpec<AnisotropicDiffusionIn, AnisotropicDiffusionOut, AnisotropicDiffusionParams>(
      "denoise.anisotropic_diffusion", 2)
      .doc("Catte-regularised anisotropic diffusion with Weickert's diffusivity and a decaying lambda and sigma, in "
           "semi-implicit AOS or explicit Euler steps (thesis 3.2, eqs. 3.5-3.9). The output is still Rician-biased "
           "(follow it with denoise.bias_correct); the method and the measured defaults are in docs/denoising.md.")
      .input("image", &AnisotropicDiffusionIn::image, "noisy image, 2D or 3D")
      .output("denoised", &AnisotropicDiffusionOut::denoised, "diffused image on the input grid")
      .param("lambda0", &AnisotropicDiffusionParams::lambda0, "intensity/mm", in_range(1e-6, 1e9),
             "initial contrast parameter (gradient threshold)")
      .param("sigma0_mm", &AnisotropicDiffusionParams::sigma0_mm, "mm", in_range(0.0, 50.0),
             "initial Gaussian regularisation sd");
  return schedule_params(spec).run(&anisotropic_diffusion_run);
}

}  // namespace mf::nodes::denoise
