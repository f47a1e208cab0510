#include "nodes/image/crop.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mf::nodes::image {

std::array<std::array<std::int64_t, 3>, 2> voxel_box(const Grid& grid, std::array<double, 3> lo_mm,
                                                     std::array<double, 3> hi_mm, double margin_mm) {
  for (int a = 0; a < 3; ++a) lo_mm[a] -= margin_mm, hi_mm[a] += margin_mm;
  // The box's 8 corners in voxel indices; an oblique grid takes their bounding box.
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int c = 0; c < 8; ++c) {
    const auto ijk = grid.to_index({(c & 1) ? hi_mm[0] : lo_mm[0], (c & 2) ? hi_mm[1] : lo_mm[1], (c & 4) ? hi_mm[2] : lo_mm[2]});
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], ijk[a]), hi[a] = std::max(hi[a], ijk[a]);
  }
  std::array<std::array<std::int64_t, 3>, 2> box;
  for (int a = 0; a < 3; ++a) {
    box[0][a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo[a] - 1e-6)));
    box[1][a] = std::min<std::int64_t>(grid.dims[a] - 1, static_cast<std::int64_t>(std::floor(hi[a] + 1e-6)));
    if (box[0][a] > box[1][a])
      throw Error("the crop box misses the image (" + grid.describe() + ") along axis " + std::to_string(a),
                  "give box_min_mm/box_max_mm in world RAS millimetres inside the image; `morphflow info` shows its extent");
  }
  return box;
}

Image crop_image(const Image& img, const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& hi) {
  Grid g = img.grid;
  for (int a = 0; a < 3; ++a) g.dims[a] = hi[a] - lo[a] + 1;
  g.origin = img.grid.to_world({static_cast<double>(lo[0]), static_cast<double>(lo[1]), static_cast<double>(lo[2])});
  Image out(g);
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      std::copy_n(&img.data[img.grid.index(lo[0], lo[1] + j, lo[2] + k)], g.dims[0], &out.data[g.index(0, j, k)]);
  return out;
}

CropOut crop_run(const CropIn& in, const CropParams& p, const Context&) {
  const Image& img = *in.image;
  std::array<double, 3> lo{}, hi{};
  if (in.mask) {
    if (!p.box_min_mm.empty())
      throw Error("image.crop got both a mask and a box", "give the mask (its bounding box is used) or box_min_mm/box_max_mm");
    lo = {1e300, 1e300, 1e300}, hi = {-1e300, -1e300, -1e300};
    const Grid& mg = in.mask->grid;
    bool any = false;
    for (std::int64_t k = 0; k < mg.dims[2]; ++k)
      for (std::int64_t j = 0; j < mg.dims[1]; ++j)
        for (std::int64_t i = 0; i < mg.dims[0]; ++i) {
          if (in.mask->data[mg.index(i, j, k)] <= 0.5f) continue;
          any = true;
          const auto x = mg.to_world({double(i), double(j), double(k)});
          for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
        }
    if (!any) throw Error("the crop mask is empty", "a mask voxel counts when its value is above 0.5");
  } else {
    if (p.box_min_mm.size() != 3 || p.box_max_mm.size() != 3)
      throw Error("image.crop needs a mask or box_min_mm and box_max_mm (3 values each)",
                  "e.g. box_min_mm: [-80, -120, -60], box_max_mm: [80, 90, 100] (world RAS mm)");
    for (int a = 0; a < 3; ++a) lo[a] = std::min(p.box_min_mm[a], p.box_max_mm[a]), hi[a] = std::max(p.box_min_mm[a], p.box_max_mm[a]);
  }
  const auto box = voxel_box(img.grid, lo, hi, p.margin_mm);
  return {std::make_shared<Image>(crop_image(img, box[0], box[1]))};
}

NodeType crop_node() {
  return NodeSpec<CropIn, CropOut, CropParams>("image.crop", 1)
      .doc("Keeps the voxels inside a world box, or inside a mask's bounding box, grown by a margin; world "
           "positions are unchanged.")
      .input("image", &CropIn::image, "image to crop")
      .optional_input("mask", &CropIn::mask, "crop to this mask's bounding box (voxels above 0.5)")
      .output("cropped", &CropOut::cropped, "the cropped image")
      .param("box_min_mm", &CropParams::box_min_mm, "mm", any_value(), "world RAS corner of the box (with box_max_mm)")
      .param("box_max_mm", &CropParams::box_max_mm, "mm", any_value(), "opposite world RAS corner")
      .param("margin_mm", &CropParams::margin_mm, "mm", in_range(0.0, 1000.0), "grow the box by this much on every side")
      .run(&crop_run);
}

}  // namespace mf::nodes::image
