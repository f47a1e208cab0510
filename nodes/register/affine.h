// register.affine: rigid / similarity / affine intensity registration of moving to fixed, coarse to fine.
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf::nodes::registration {

struct AffineIn { std::shared_ptr<const Image> fixed, moving, fixed_mask; };
struct AffineOut {
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> warped;
  std::shared_ptr<const Scalars> stats;
};
struct AffineParams {
  std::string transform = "affine";  ///< rigid, similarity, affine
  std::string metric = "sad";
  int levels = 3;
  int iterations = 200;              ///< per level, at most
  int samples = 20000;               ///< fixed-image samples per level (all voxels when fewer)
  std::string init = "centre_of_mass";
  int histogram_bins = 64;           ///< nmi only
  double step_mm = 0.0;              ///< first step per level; 0 = the level's largest voxel spacing
  double min_step_mm = 1e-4;         ///< stop a level when a step moves less than this
};

AffineOut affine_run(const AffineIn& in, const AffineParams& p, const Context& ctx);
NodeType affine_node();

}  // namespace mf::nodes::registration
