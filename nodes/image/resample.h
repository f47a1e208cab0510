// image.resample: an image onto a new voxel spacing, or onto another image's grid.
#pragma once
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct ResampleIn { std::shared_ptr<const Image> image, reference; };
struct ResampleOut { std::shared_ptr<const Image> resampled; };
struct ResampleParams {
  std::vector<double> spacing_mm;  ///< empty: use the reference; one value: isotropic; three: per axis
  std::string interpolation = "linear";
  bool antialias = true;
};

/// The grid with `spacing` over the same extent and orientation as `grid` (voxel 0 stays where it is).
Grid respaced_grid(const Grid& grid, const std::array<double, 3>& spacing);

ResampleOut resample_run(const ResampleIn& in, const ResampleParams& p, const Context& ctx);
NodeType resample_node();

}  // namespace mf::nodes::image
