// image.isosurface: the triangle surface where an image crosses a threshold (flying edges), world mm.
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::image {

struct IsosurfaceIn { std::shared_ptr<const Image> image; };
struct IsosurfaceOut {
  std::shared_ptr<const Surface> surface;
  std::shared_ptr<const Scalars> stats;
};
struct IsosurfaceParams {
  double threshold = 0.5;
  double sigma_mm = 0.0;               ///< Gaussian pre-smoothing; 0 = none
  std::string components = "largest";  ///< largest | all
  bool close_at_border = true;         ///< pad one voxel of background so the surface is closed
};

IsosurfaceOut isosurface_run(const IsosurfaceIn& in, const IsosurfaceParams& p, const Context& ctx);
NodeType isosurface_node();

}  // namespace mf::nodes::image
