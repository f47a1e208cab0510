// mesh.voxelize: a closed surface (or a volume mesh's boundary) to an anti-aliased binary image.
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct VoxelizeIn {
  std::shared_ptr<const Surface> surface;
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Image> reference;
};
struct VoxelizeOut {
  std::shared_ptr<const Image> image;
  std::shared_ptr<const Scalars> stats;
};
struct VoxelizeParams {
  double spacing_mm = 1.0;   ///< without a reference: isotropic voxel size
  double margin_mm = 3.0;    ///< without a reference: background around the surface's bounding box
  double sigma_vox = 0.65;   ///< Gaussian anti-aliasing sd in voxels; 0 = binary
  std::string inside = "parity";  ///< parity | nonzero
};

/// The axis-aligned (RAS) grid of isotropic `spacing_mm` voxels centred on the points' bounding box,
/// reaching `margin_mm` beyond it on every side (at least).
Grid bounding_grid(const std::vector<std::array<double, 3>>& points, double spacing_mm, double margin_mm);

/// Separable Gaussian blur of a volume in place, sd `sigma_vox` voxels on every axis (axes of one voxel
/// are left alone), kernel truncated at 3 sd, borders replicated.
void blur_voxels(std::vector<float>& data, const Grid& grid, double sigma_vox);

VoxelizeOut voxelize_run(const VoxelizeIn& in, const VoxelizeParams& p, const Context& ctx);
NodeType voxelize_node();

}  // namespace mf::nodes::mesh
