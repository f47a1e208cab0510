// denoise.nlm: non-local means (Buades et al. 2005) and its unbiased Rician variant UNLM (Manjon et al. 2008).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct NlmIn { std::shared_ptr<const Image> image; };
struct NlmOut { std::shared_ptr<const Image> denoised; };
struct NlmParams {
  bool unbiased = false;      ///< UNLM: average M^2, then sqrt(max(. - 2 sigma^2, 0))
  double noise_sigma = 0.0;   ///< required (bind it to the noise estimate)
  double h_per_sigma = 1.2;   ///< h = 1.2 sigma (Manjon et al. 2008)
  int search_radius_vox = 5;  ///< 11^d search window
  int patch_radius_vox = 2;   ///< 5^d patches
};

NlmOut nlm_run(const NlmIn& in, const NlmParams& p, const Context& ctx);
NodeType nlm_node();

}  // namespace mf::nodes::denoise
