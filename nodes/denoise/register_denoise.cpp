#include "nodes/denoise/register_denoise.h"

#include "framework/registry.h"
#include "nodes/denoise/anisotropic_diffusion.h"
#include "nodes/denoise/bias_correct.h"
#include "nodes/denoise/fcm_classify.h"
#include "nodes/denoise/gaussian.h"
#include "nodes/denoise/lmmse.h"
#include "nodes/denoise/nlm.h"
#include "nodes/denoise/noise_estimate.h"
#include "nodes/denoise/optimise_parameters.h"
#include "nodes/denoise/perona_malik.h"
#include "nodes/denoise/synthetic_model.h"

namespace mf {

void register_denoise_nodes(Registry& r) {
  r.add(nodes::denoise::fcm_classify_node());
  r.add(nodes::denoise::noise_estimate_node());
  r.add(nodes::denoise::synthetic_model_node());
  r.add(nodes::denoise::anisotropic_diffusion_node());
  r.add(nodes::denoise::optimise_parameters_node());
  r.add(nodes::denoise::bias_correct_node());
  r.add(nodes::denoise::gaussian_node());
  r.add(nodes::denoise::perona_malik_node());
  r.add(nodes::denoise::lmmse_node());
  r.add(nodes::denoise::nlm_node());
}

}  // namespace mf
