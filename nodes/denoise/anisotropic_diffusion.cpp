#include "nodes/denoise/anisotropic_diffusion.h"

#include <cstdio>

#include "nodes/denoise/diffusion.h"

namespace mf::nodes::denoise {

AnisotropicDiffusionOut anisotropic_diffusion_run(const AnisotropicDiffusionIn& in, const AnisotropicDiffusionParams& p,
                                                  const Context& ctx) {
  DiffusionSchedule s;
  s.lambda0 = p.lambda0;
  s.sigma0_mm = p.sigma0_mm;
  s.alpha = p.alpha;
  s.beta = p.beta;
  s.m = p.m;
  s.scheme = scheme_named(p.scheme);
  s.dt = p.dt;
  s.max_time = p.max_time;
  s.max_iterations = p.max_iterations;
  s.tolerance = p.tolerance;
  DiffusionStats st;
  Image out = diffuse(*in.image, s, ctx, &st);
  char line[128];
  std::snprintf(line, sizeof line, "diffusion: %d iterations to t = %.4g mm^2%s", st.iterations, st.time,
                st.converged ? " (converged)" : " (stopped at max_time or max_iterations)");
  ctx.log(line);
  return {std::make_shared<Image>(std::move(out))};
}

NodeType anisotropic_diffusion_node() {
  return NodeSpec<AnisotropicDiffusionIn, AnisotropicDiffusionOut, AnisotropicDiffusionParams>(
             "denoise.anisotropic_diffusion", 2)
      .doc("dI/dt = div(g(|grad G_sigma * I|) grad I) (Catte et al. 1992; thesis eq. 3.5) with Weickert's "
           "diffusivity g(s) = 1 - exp(-C_m / (s/lambda)^(2m)), C_m the root of exp(C) = 1 + 2mC so that lambda is "
           "the flux maximum (Weickert 1998; the thesis writes the exponent as m, eq. 3.6, and cites his m = 4, "
           "C_4 = 3.31488), lambda = lambda0 exp(-t/alpha) and sigma = max(0, sigma0 (1 - t/beta)) (eqs. 3.7-3.9). "
           "scheme aos: semi-implicit additive operator splitting, stable for any step (dt 0 = 5 mm^2, six steps "
           "to t = 30; the thesis's scheme converged within 5 iterations); explicit: forward Euler at the stable "
           "step. No flux across the border; runs until the mean change rate falls below tolerance or max_time. "
           "Defaults differ from the thesis where measurement said so (bench/RESULTS.md, colin27 and the held-out "
           "icbm152): aos instead of explicit (3x faster, lower MSE), m = 1 instead of 4 and beta = 0 (sigma kept "
           "at sigma0) instead of 10 (each lower MSE at nearly every sigma); the thesis's setting is "
           "scheme: explicit, m: 4, beta: 10. The output is still Rician-biased: follow it with "
           "denoise.bias_correct.")
      .input("image", &AnisotropicDiffusionIn::image, "noisy image, 2D or 3D")
      .output("denoised", &AnisotropicDiffusionOut::denoised, "diffused image on the input grid")
      .param("lambda0", &AnisotropicDiffusionParams::lambda0, "intensity/mm", in_range(1e-6, 1e9),
             "initial contrast parameter (gradient threshold)")
      .param("sigma0_mm", &AnisotropicDiffusionParams::sigma0_mm, "mm", in_range(0.0, 50.0),
             "initial Gaussian regularisation sd")
      .param("alpha", &AnisotropicDiffusionParams::alpha, "mm^2", in_range(0.0, 1e6), "lambda decay time; 0 = constant")
      .param("beta", &AnisotropicDiffusionParams::beta, "mm^2", in_range(0.0, 1e6), "sigma ramp length; 0 = constant sigma0 (thesis: 10)")
      .param("m", &AnisotropicDiffusionParams::m, "", in_range(1, 6), "Weickert exponent: g ~ exp(-C_m (lambda/s)^(2m)) (thesis: 4)")
      .choice("scheme", &AnisotropicDiffusionParams::scheme, {"aos", "explicit"},
              "time stepping: semi-implicit AOS (any step) or explicit Euler (at most the stable step)")
      .param("dt", &AnisotropicDiffusionParams::dt, "mm^2", at_least(0.0),
             "time step; 0 = the scheme's default (aos: 5, explicit: the stable limit)")
      .param("max_time", &AnisotropicDiffusionParams::max_time, "mm^2", in_range(0.0, 1e6), "diffusion time cap")
      .param("max_iterations", &AnisotropicDiffusionParams::max_iterations, "", in_range(1, 1000000), "iteration cap")
      .param("tolerance", &AnisotropicDiffusionParams::tolerance, "", in_range(0.0, 1.0),
             "stop when mean |dI/dt| < tolerance * mean |I|; 0 = run to max_time")
      .run(&anisotropic_diffusion_run);
}

}  // namespace mf::nodes::denoise
