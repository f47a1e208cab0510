// mesh.phantom: a seeded hexahedral mesh of a bent, lobed superellipsoid, an atlas FE mesh made from nothing.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct MeshPhantomIn {};
struct MeshPhantomOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct MeshPhantomParams {
  int cells = 10;                            ///< hexahedra along each edge of the inner cube and each face of the shell
  int layers = 5;                            ///< hexahedra through the shell, inner cube to surface
  std::vector<double> radii_mm{36, 28, 22};  ///< semi-axes of the ellipsoid along x, y, z
  double exponent = 4;                       ///< superellipsoid |x|^e + |y|^e + |z|^e = 1: 2 an ellipsoid, larger boxier
  int lobes = 6;                             ///< bulges (even-numbered) and dents (odd-numbered)
  double lobe_height = 0.35;                 ///< a bulge's relative change of radius at its centre; a dent's -0.6x this
  double lobe_width = 0.35;                  ///< angular sd of a lobe, radians
  double bend_deg = 60;                      ///< the long (x) axis bent in the x-y plane by this angle end to end
  int seed = 1;                              ///< chooses the lobe directions
};

/// The cube [-1, 1]^3 onto the unit ball, the cube's faces onto the sphere (x' = x sqrt(1 - y^2/2 - z^2/2 +
/// y^2 z^2 / 3) and cyclically): smooth, and it spreads a face's grid evenly over its sixth of the sphere.
std::array<double, 3> cube_to_ball(const std::array<double, 3>& c);

MeshPhantomOut mesh_phantom_run(const MeshPhantomIn& in, const MeshPhantomParams& p, const Context& ctx);
NodeType mesh_phantom_node();

}  // namespace mf::nodes::mesh
