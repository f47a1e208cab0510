#include "nodes/denoise/perona_malik.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nodes/denoise/diffusion.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::quantile;

double gradient_quantile(const Image& img, double q) {
  const auto& d = img.grid.dims;
  std::vector<float> mag(img.data.size());
  parallel_for(0, d[1] * d[2], 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t r = lo; r < hi; ++r) {
      const std::int64_t j = r % d[1], k = r / d[1];
      for (std::int64_t i = 0; i < d[0]; ++i) {
        double s2 = 0;
        const std::int64_t ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (d[a] < 2) continue;
          std::int64_t lo_i[3] = {i, j, k}, hi_i[3] = {i, j, k};
          lo_i[a] = std::max<std::int64_t>(ijk[a] - 1, 0);
          hi_i[a] = std::min<std::int64_t>(ijk[a] + 1, d[a] - 1);
          const double g = (img.at(hi_i[0], hi_i[1], hi_i[2]) - img.at(lo_i[0], lo_i[1], lo_i[2])) /
                           (static_cast<double>(hi_i[a] - lo_i[a]) * img.grid.spacing[a]);
          s2 += g * g;
        }
        mag[img.grid.index(i, j, k)] = static_cast<float>(std::sqrt(s2));
      }
    }
  });
  return quantile(mag, q);
}

PeronaMalikOut perona_malik_run(const PeronaMalikIn& in, const PeronaMalikParams& p, const Context& ctx) {
  double lambda = p.lambda;
  if (p.rule == "adpm") {
    lambda = gradient_quantile(*in.image, p.gradient_quantile);  // Perona & Malik 1990, after Canny
  } else if (p.rule == "adbl") {
    if (!(p.noise_sigma > 0))
      throw Error("rule adbl needs the noise level but noise_sigma is 0",
                  "bind it to the noise estimate, e.g. noise_sigma: {from: sigma.noise, key: sigma}");
    lambda = p.lambda_per_sigma * p.noise_sigma;  // Black et al. 1998; thesis 3.4.1.2
  }
  if (!(lambda > 0))
    throw Error("the " + p.rule + " rule gave lambda = " + std::to_string(lambda) + " (a flat image?)",
                "use rule: fixed with a positive lambda");
  char line[96];
  std::snprintf(line, sizeof line, "perona-malik (%s): lambda = %.4g intensity/mm", p.rule.c_str(), lambda);
  ctx.log(line);
  DiffusionSchedule s;
  s.diffusivity = p.function == "rational" ? Diffusivity::perona_malik_rational : Diffusivity::perona_malik_exp;
  s.lambda0 = lambda;
  s.sigma0_mm = 0;  // the original model: no regularisation, constant lambda
  s.alpha_mm2 = 0;
  s.beta_mm2 = 0;
  s.scheme = "explicit";  // the classical scheme
  s.dt_mm2 = p.dt_mm2;
  s.max_time_mm2 = p.time_mm2;
  s.max_iterations = 1000000;
  s.tolerance = 0;
  return {std::make_shared<Image>(diffuse(*in.image, s, ctx))};
}

NodeType perona_malik_node() {
  return NodeSpec<PeronaMalikIn, PeronaMalikOut, PeronaMalikParams>("denoise.perona_malik", 1)
      .doc("Perona & Malik (1990) diffusion, constant lambda, no regularisation, for a fixed time. lambda from the "
           "rule: adpm = the gradient_quantile (90%) point of the gradient-magnitude histogram (Perona & Malik), "
           "adbl = lambda_per_sigma * noise_sigma (Black et al. 1998; the thesis used 2 sigma), or fixed. The same "
           "explicit scheme as denoise.anisotropic_diffusion; the output is Rician-biased.")
      .input("image", &PeronaMalikIn::image, "noisy image")
      .output("denoised", &PeronaMalikOut::denoised, "diffused image")
      .choice("rule", &PeronaMalikParams::rule, {"adpm", "adbl", "fixed"}, "how lambda is chosen")
      .choice("function", &PeronaMalikParams::function, {"exp", "rational"}, "diffusivity, thesis eq. 3.3 or 3.4")
      .param("lambda", &PeronaMalikParams::lambda, "intensity/mm", in_range(1e-6, 1e9), "lambda for rule = fixed")
      .param("gradient_quantile", &PeronaMalikParams::gradient_quantile, "", in_range(0.0, 1.0), "ADPM histogram point")
      .param("noise_sigma", &PeronaMalikParams::noise_sigma, "intensity", at_least(0.0), "noise sd for rule = adbl")
      .param("lambda_per_sigma", &PeronaMalikParams::lambda_per_sigma, "1/mm", in_range(0.0, 1e6), "ADBL factor c")
      .param("time_mm2", &PeronaMalikParams::time_mm2, "mm^2", in_range(0.0, 1e6), "diffusion time")
      .param("dt_mm2", &PeronaMalikParams::dt_mm2, "mm^2", at_least(0.0), "time step; 0 = the stable limit")
      .run(&perona_malik_run);
}

}  // namespace mf::nodes::denoise
