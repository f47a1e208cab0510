// image.crop: the part of an image inside a world box, or around a mask's bounding box.
#pragma once
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::image {

struct CropIn { std::shared_ptr<const Image> image, mask; };
struct CropOut { std::shared_ptr<const Image> cropped; };
struct CropParams {
  std::vector<double> box_min_mm, box_max_mm;  ///< world RAS corners; empty with a mask
  double margin_mm = 0.0;
};

/// The voxel box [lo, hi] (inclusive) of `grid` whose centres lie inside the world box grown by margin.
/// Throws when the box misses the grid.
std::array<std::array<std::int64_t, 3>, 2> voxel_box(const Grid& grid, std::array<double, 3> lo_mm,
                                                     std::array<double, 3> hi_mm, double margin_mm);
/// The sub-image [lo, hi] (inclusive voxel indices), world positions unchanged.
Image crop_image(const Image& img, const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& hi);

CropOut crop_run(const CropIn& in, const CropParams& p, const Context& ctx);
NodeType crop_node();

}  // namespace mf::nodes::image
