// eval.image_similarity: MSE, PSNR, SSIM and QILV of an image against a reference, whole and masked.
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::eval {

struct ImageSimilarityIn { std::shared_ptr<const Image> image, reference, mask; };
struct ImageSimilarityOut { std::shared_ptr<const Scalars> metrics; };
struct ImageSimilarityParams {
  double peak = 255.0;            ///< PSNR peak and the SSIM/QILV dynamic range L
  double mask_threshold = 10.0;   ///< without a mask input: mask = reference > mask_threshold
  double window_sigma_vox = 1.5;  ///< SSIM/QILV Gaussian window
};

ImageSimilarityOut image_similarity_run(const ImageSimilarityIn& in, const ImageSimilarityParams& p, const Context& ctx);
NodeType image_similarity_node();

}  // namespace mf::nodes::eval
