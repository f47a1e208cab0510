// denoise.synthetic_model: Rician noise of a given sd on a noise-free image (thesis 3.3.3).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct SyntheticModelIn { std::shared_ptr<const Image> image; };
struct SyntheticModelOut { std::shared_ptr<const Image> noisy; };
struct SyntheticModelParams {
  double sigma = 10.0;     ///< noise sd per channel (bind it to the noise estimate)
  int seed = 1;
  double phase_rad = 0.0;  ///< signal phase theta; any value gives the same distribution
};

SyntheticModelOut synthetic_model_run(const SyntheticModelIn& in, const SyntheticModelParams& p, const Context& ctx);
NodeType synthetic_model_node();

}  // namespace mf::nodes::denoise
