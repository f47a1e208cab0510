// denoise.fcm_classify: FCM_S pre-classification giving the contrast model (pseudo ground truth) of thesis 3.3.1.
#pragma once
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::denoise {

struct FcmClassifyIn { std::shared_ptr<const Image> image; };
struct FcmClassifyOut {
  std::shared_ptr<const Image> labels, pseudo_truth;
  std::shared_ptr<const Scalars> centres;
};
struct FcmClassifyParams {
  int classes = 5;                  ///< used when prototypes is empty
  std::vector<double> prototypes;   ///< initial centres, e.g. [0, 25, 50, 100, 150]; sets the class count
  double nu = 0.7;                  ///< neighbourhood factor; 0.85 for very noisy images (sigma >= 25 on 8 bits)
  int max_iterations = 100;
  double tolerance = 1e-3;          ///< relative to the intensity range
};

FcmClassifyOut fcm_classify_run(const FcmClassifyIn& in, const FcmClassifyParams& p, const Context& ctx);
NodeType fcm_classify_node();

}  // namespace mf::nodes::denoise
