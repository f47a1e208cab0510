// Sampling an image between voxels: trilinear, or cubic B-spline (Unser 1993) with prefiltered coefficients.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "nodes/types/bspline.h"
#include "nodes/types/image.h"
#include "nodes/types/transform.h"

namespace mf {

enum class Interpolation { Linear, Cubic };

/// "linear" or "cubic" (the spelling of the nodes' `interpolation` param).
Interpolation interpolation_from_name(const std::string& name);

/// Samples one image at world points. Points within half a voxel outside the grid take the border value
/// (so resampling onto the same grid never leaves a dark rim); further out they get `outside`. Cubic
/// interpolates the samples exactly (the B-spline coefficients are prefiltered once, mirror boundaries).
/// Thread-safe; holds a reference to the image.
class ImageSampler {
 public:
  ImageSampler(const Image& image, Interpolation mode);
  float at_world(const std::array<double, 3>& x, float outside) const { return at_index(map_(x), outside); }
  float at_index(const std::array<double, 3>& ijk, float outside) const;
  /// Trilinear value at world point x and its world-space gradient (the exact derivative of the
  /// trilinear interpolant); false, leaving both untouched, beyond half a voxel outside the grid.
  bool linear_with_gradient(const std::array<double, 3>& x, float& value, std::array<double, 3>& gradient) const;
  /// The same with the sampler's own interpolation (cubic: C1 everywhere, which gradient-based optimisers want).
  bool value_and_gradient(const std::array<double, 3>& x, float& value, std::array<double, 3>& gradient) const;
  const IndexMap& index_map() const { return map_; }

 private:
  float linear(const std::array<double, 3>& ijk) const;
  float cubic(const std::array<double, 3>& ijk) const;
  const Image& image_;
  Interpolation mode_;
  IndexMap map_;
  std::vector<float> coefficients_;  ///< cubic only
};

/// The moving image sampled at T(x) for every voxel centre x of `target` (parallel over rows).
Image warp_image(const Image& moving, const Grid& target, const Transform& t, Interpolation mode, float outside);

/// moving(x + u(x)) at every voxel x of u's grid: warp_image for a dense field on the target grid itself.
Image warp_by_field(const Image& moving, const Field& u, Interpolation mode, float outside);

/// In-place cubic B-spline prefilter of a volume along every axis longer than one voxel (mirror boundaries).
void bspline_prefilter(std::vector<float>& data, const std::array<std::int64_t, 3>& dims);

}  // namespace mf
