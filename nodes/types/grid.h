// Voxel-grid geometry shared by images and fields: world = origin + direction * (spacing .* index), in mm.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "framework/bytes.h"
#include "framework/digest.h"

namespace mf {

/// World frame: RAS (x = left->Right, y = posterior->Anterior, z = inferior->Superior), millimetres.
/// Every reader and writer converts to and from this (e.g. MetaImage/ITK files are LPS).
struct Grid {
  std::array<std::int64_t, 3> dims{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};            ///< mm
  std::array<double, 3> origin{0, 0, 0};             ///< world mm of voxel (0,0,0)
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major 3x3, columns = axis directions

  std::int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const { return i + dims[0] * (j + dims[1] * k); }
  /// World position of a (possibly fractional) voxel index.
  std::array<double, 3> to_world(const std::array<double, 3>& ijk) const;
  /// Continuous voxel index of a world point.
  std::array<double, 3> to_index(const std::array<double, 3>& xyz) const;
  bool same_geometry(const Grid& other, double tolerance = 1e-6) const;
  /// Same direction cosines (axes parallel, in the same order): index maps between the grids factor per axis.
  bool same_orientation(const Grid& other, double tolerance = 1e-12) const;
  void hash(Hasher& h) const;
  void encode(ByteWriter& w) const;
  static Grid decode(ByteReader& r);
  /// "181x217x181 @ 1x1x1 mm"
  std::string describe() const;
};

/// Throws unless `a` and `b` have the same geometry to 1e-4 (mm, and direction cosines): the one check of
/// inputs that must share a grid. `what_a` and `what_b` name them in the message, e.g. "input 'mask'";
/// the help asks to resample `a` onto `b`'s grid.
void require_same_grid(const Grid& a, const Grid& b, std::string_view what_a, std::string_view what_b);

}  // namespace mf
