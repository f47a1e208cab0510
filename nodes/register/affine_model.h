// Parameterisations of a global transform about a centre: rigid (6), similarity (7) and affine (12).
#pragma once
#include <array>
#include <string>
#include <vector>

namespace mf::nodes::registration {

enum class AffineKind { Rigid, Similarity, Affine };
AffineKind affine_kind_from_name(const std::string& name);

/// y = A(p) (x - c) + c + t(p), world mm. Parameters: t (3, mm), then a rotation vector (3, rad) and,
/// for similarity, log scale (1); for affine the 9 entries of A - I instead of rotation and scale.
/// Parameter 0 is identity. Rotations are Rodrigues vectors, so small steps are well conditioned.
struct AffineModel {
  AffineKind kind = AffineKind::Affine;
  std::array<double, 3> centre{0, 0, 0};

  int parameter_count() const;
  /// The row-major 3x4 matrix [A | b] with y = A x + b.
  std::array<double, 12> matrix(const std::vector<double>& p) const;
  /// d[A | b]/dp_k for every parameter (central differences of `matrix`, exact to ~1e-9).
  std::vector<std::array<double, 12>> derivatives(const std::vector<double>& p) const;
  /// A unit step of each parameter moves a point at distance `radius_mm` from the centre by about 1 mm.
  std::vector<double> unit_steps(double radius_mm) const;
  /// The parameters of the rotation part of `rotation` (row-major 3x3, proper) for rigid/similarity, or of
  /// the matrix itself for affine; translation `t`.
  std::vector<double> parameters_of(const std::array<double, 9>& a, const std::array<double, 3>& t) const;
};

/// The 4x4 homogeneous form of a 3x4 matrix.
std::array<double, 16> homogeneous(const std::array<double, 12>& m);

}  // namespace mf::nodes::registration
