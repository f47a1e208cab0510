// Scalar float32 volumes (images) and 3-component displacement fields on a voxel grid.
#pragma once
#include <memory>
#include <vector>

#include "framework/value.h"
#include "nodes/types/grid.h"

namespace mf {

/// A scalar volume, x fastest. A 2D image is a volume with dims[2] == 1.
class Image final : public Value {
 public:
  static constexpr const char* kTypeName = "image";
  Image() = default;
  /// A zero-filled image on `grid`.
  explicit Image(const Grid& grid) : grid(grid), data(static_cast<std::size_t>(grid.voxel_count()), 0.0f) {}

  Grid grid;
  std::vector<float> data;

  float at(std::int64_t i, std::int64_t j, std::int64_t k) const { return data[grid.index(i, j, k)]; }
  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

/// A displacement field u(x) in world mm on a grid: T(x) = x + u(x) (the transformix convention:
/// maps a fixed-image point to the moving-image point). Components interleaved: data[3*v + c].
class Field final : public Value {
 public:
  static constexpr const char* kTypeName = "field";
  Field() = default;
  explicit Field(const Grid& grid) : grid(grid), data(3 * static_cast<std::size_t>(grid.voxel_count()), 0.0f) {}

  Grid grid;
  std::vector<float> data;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

}  // namespace mf
