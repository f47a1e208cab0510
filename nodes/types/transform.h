// Spatial transforms: a chain of affine, dense-field and cubic B-spline elements, sampled at any world point.
// Like a displacement field, a transform maps fixed-image points to moving-image points (world mm, RAS).
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "framework/value.h"
#include "nodes/types/bspline.h"
#include "nodes/types/image.h"

namespace mf {

struct TransformElement {
  enum class Kind : std::uint8_t { Affine = 0, Displacement = 1, BSpline = 2 };
  Kind kind = Kind::Affine;
  /// Affine: row-major 4x4 on homogeneous world mm coordinates.
  std::array<double, 16> matrix{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  /// Displacement: x -> x + u(x), u trilinearly interpolated, zero outside the field's grid.
  std::shared_ptr<const Field> field;
  /// BSpline: x -> x + u(x), u the exact cubic B-spline of the control lattice (C2).
  std::shared_ptr<const BSplineField> bspline;

  static TransformElement affine(const std::array<double, 16>& matrix);
  static TransformElement displacement(std::shared_ptr<const Field> field);
  static TransformElement ffd(std::shared_ptr<const BSplineField> bspline);
};

/// The chain order: a fixed-space point x meets elements[0] first and leaves the last element as the
/// moving-space point, T(x) = e_n(...e_1(e_0(x))). Registration builds it as
///   [ffd_k, ..., ffd_2, ffd_1, affine]  =  T_G o T_N   (thesis section 4.4: the global transform last)
/// so every control lattice lives in the fixed image's world space: a new FFD level is *prepended*, and
/// its unary costs sample the moving image already warped by the incoming chain at x + d (one resampled
/// image per cycle, no per-label chain evaluation). An affine given in moving space is appended.
class Transform final : public Value {
 public:
  static constexpr const char* kTypeName = "transform";
  std::vector<TransformElement> elements;  ///< empty = identity
  /// The fixed image grid the transform was estimated on, when known (registration nodes set it): the
  /// output grid an elastix file states (Size/Spacing/Origin/Direction, transformix's `-def all`). It does
  /// not change where the transform is defined (everywhere); prepend and append keep it.
  std::optional<Grid> domain;

  static std::shared_ptr<Transform> affine(const std::array<double, 16>& matrix);
  /// A new chain with `e` applied before this one (e meets fixed-space points first).
  std::shared_ptr<Transform> prepend(TransformElement e) const;
  /// A new chain with `e` applied after this one (e receives this chain's moving-space points).
  std::shared_ptr<Transform> append(TransformElement e) const;

  std::array<double, 3> apply(const std::array<double, 3>& x) const;
  /// T(x) and its Jacobian dT/dx (row-major 3x3) by the chain rule through every element.
  std::array<double, 3> apply_with_jacobian(const std::array<double, 3>& x, std::array<double, 9>& jacobian) const;
  /// Maps every point in place, in parallel, each element's world-to-index inverse computed once.
  void apply_batch(std::vector<std::array<double, 3>>& points) const;
  /// T(x) - x at the centre of every voxel of `grid` (the transformix displacement field), in parallel.
  std::shared_ptr<Field> to_field(const Grid& grid) const;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

/// A transform prepared for sampling many points: every element's world-to-index inverse computed once.
/// Holds a reference: the transform must outlive it. Thread-safe (const).
class TransformSampler {
 public:
  explicit TransformSampler(const Transform& t);
  std::array<double, 3> apply(std::array<double, 3> x) const;
  /// apply() to each of n points in place, element by element (one element's coefficients stay in cache
  /// across the points; the same sums per point, so the same bits).
  void apply_each(std::array<double, 3>* points, std::size_t n) const;
  /// T(x) and dT/dx (row-major 3x3), by the chain rule through every element.
  std::array<double, 3> apply_with_jacobian(std::array<double, 3> x, std::array<double, 9>& jacobian) const;
  bool is_identity() const { return elements_.empty(); }

 private:
  std::array<double, 3> step(std::size_t i, const std::array<double, 3>& p, std::array<double, 9>* jac) const;
  const std::vector<TransformElement>& elements_;
  std::vector<IndexMap> maps_;
};

/// Trilinear sample of a field's displacement at a world point (zero outside the grid).
std::array<double, 3> sample_displacement(const Field& field, const std::array<double, 3>& x);
/// The same with IndexMap(field.grid) computed once by the caller (loops over many points).
std::array<double, 3> sample_displacement(const Field& field, const IndexMap& map, const std::array<double, 3>& x);

}  // namespace mf
