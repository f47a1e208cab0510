// mesh.deform_known: a mesh moved by a known smooth, invertible map (seeded Gaussian bumps, then an affine
// about the mesh's centre), the exact truth of the level-1 routine (thesis section 6.2).
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct DeformKnownIn {
  std::shared_ptr<const Mesh> mesh;
};
struct DeformKnownOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Surface> surface;
  std::shared_ptr<const Scalars> stats;
};
struct DeformKnownParams {
  int bumps = 4;                              ///< Gaussian bumps summed
  double amplitude_mm = 2.0;                  ///< peak displacement of each bump
  double width_mm = 20.0;                     ///< Gaussian sd of each bump
  std::string directions = "random";          ///< random | radial
  std::vector<double> rotation_deg{0, 0, 0};  ///< about x, then y, then z, through the centre
  std::vector<double> scaling{1, 1, 1};       ///< along x, y, z, about the centre
  std::vector<double> translation_mm{0, 0, 0};
  int seed = 1;  ///< chooses the bumps' centres (in the mesh's bounding box) and directions
};

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;  ///< rows

/// One bump: u(x) = displacement * exp(-|x - centre|^2 / (2 sigma^2)).
struct GaussianBump {
  Vec3 centre{}, displacement{};
  double sigma = 1.0;
};

/// T(x) = c + A (x + u(x) - c) + t, u a sum of Gaussian bumps (C-infinity). When lipschitz_bound() < 1,
/// x -> x + u(x) is a diffeomorphism (|u(x) - u(y)| <= L |x - y| < |x - y| makes it injective, and
/// det(I + grad u) >= (1 - L)^3 > 0), so T is one whenever det A > 0.
struct KnownMap {
  std::vector<GaussianBump> bumps;
  Mat3 linear{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};  ///< A = S R
  Vec3 centre{}, translation{};

  Vec3 bump_displacement(const Vec3& x) const;
  /// grad u at x: row i is the gradient of component i.
  Mat3 bump_gradient(const Vec3& x) const;
  Vec3 apply(const Vec3& x) const;
  /// det of dT/dx at x = det A det(I + grad u).
  double jacobian(const Vec3& x) const;
  /// sum over bumps of |displacement| * max |grad exp| = |displacement| e^(-1/2) / sigma.
  double lipschitz_bound() const;
};

/// The map of `p` over the bounding box of `points` (its centre is c): bump centres uniform in the box,
/// directions uniform on the sphere (or radial from c), each of amplitude_mm and sd width_mm; seeded, the
/// same on every platform.
KnownMap known_map(const std::vector<Vec3>& points, const DeformKnownParams& p);

DeformKnownOut deform_known_run(const DeformKnownIn& in, const DeformKnownParams& p, const Context& ctx);
NodeType deform_known_node();

}  // namespace mf::nodes::mesh
