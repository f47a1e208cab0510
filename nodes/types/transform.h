// Spatial transforms: a chain of affine and displacement-field elements that can be sampled at any
// world point. Like a displacement field, a transform maps fixed-image points to moving-image points.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "framework/value.h"
#include "nodes/types/image.h"

namespace mf {

struct TransformElement {
  enum class Kind : std::uint8_t { Affine, Displacement };
  Kind kind = Kind::Affine;
  /// Affine: row-major 4x4 on homogeneous world mm coordinates.
  std::array<double, 16> matrix{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  /// Displacement: x -> x + u(x), u trilinearly interpolated, zero outside the field's grid.
  std::shared_ptr<const Field> field;
};

class Transform final : public Value {
 public:
  static constexpr const char* kTypeName = "transform";
  /// Applied in order: a point goes through elements[0] first. Empty = identity.
  std::vector<TransformElement> elements;

  static std::shared_ptr<Transform> affine(const std::array<double, 16>& matrix);
  std::array<double, 3> apply(const std::array<double, 3>& x) const;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

/// Trilinear sample of a field's displacement at a world point (zero outside the grid).
std::array<double, 3> sample_displacement(const Field& field, const std::array<double, 3>& x);

}  // namespace mf
