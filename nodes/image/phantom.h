// image.phantom: an analytic, seeded head-like phantom and, optionally, its smoothly deformed copy.
#pragma once
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct PhantomIn {};
struct PhantomOut {
  std::shared_ptr<const Image> image;
  std::shared_ptr<const Field> displacement;
};
struct PhantomParams {
  std::vector<int> dims{64, 64, 64};
  double spacing_mm = 2.0;
  double deform_mm = 0.0;  ///< peak amplitude of the smooth deformation; 0 = the undeformed phantom
  int seed = 1;            ///< chooses the blobs and the deformation
  double noise_sd = 0.0;   ///< additive Gaussian noise (seeded by seed)
};

PhantomOut phantom_run(const PhantomIn& in, const PhantomParams& p, const Context& ctx);
NodeType phantom_node();

}  // namespace mf::nodes::image
