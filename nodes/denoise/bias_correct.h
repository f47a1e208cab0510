// denoise.bias_correct: removes the Rician bias of a (diffused) magnitude image (thesis eq. 3.16).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct BiasCorrectIn { std::shared_ptr<const Image> image; };
struct BiasCorrectOut { std::shared_ptr<const Image> corrected; };
struct BiasCorrectParams { double noise_sigma = 0.0; };

BiasCorrectOut bias_correct_run(const BiasCorrectIn& in, const BiasCorrectParams& p, const Context& ctx);
NodeType bias_correct_node();

}  // namespace mf::nodes::denoise
