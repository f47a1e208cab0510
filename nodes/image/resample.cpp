#include "nodes/image/resample.h"

#include <cmath>

#include "nodes/image/gaussian.h"
#include "nodes/image/interpolate.h"

namespace mf::nodes::image {

Grid respaced_grid(const Grid& grid, const std::array<double, 3>& spacing) {
  Grid g = grid;
  for (int a = 0; a < 3; ++a) {
    if (grid.dims[a] == 1) continue;  // a 2D image stays 2D
    const double extent = grid.spacing[a] * static_cast<double>(grid.dims[a] - 1);
    g.dims[a] = static_cast<std::int64_t>(std::floor(extent / spacing[a] + 1e-6)) + 1;
    g.spacing[a] = spacing[a];
  }
  return g;
}

ResampleOut resample_run(const ResampleIn& in, const ResampleParams& p, const Context&) {
  const Image& img = *in.image;
  if (in.reference && !p.spacing_mm.empty())
    throw Error("image.resample got both a reference image and spacing_mm",
                "give one: the reference's grid, or spacing_mm for a new grid over the same extent");
  if (!in.reference && p.spacing_mm.empty())
    throw Error("image.resample needs a reference image or spacing_mm", "set spacing_mm, e.g. [2] or [1, 1, 2]");
  Grid target;
  if (in.reference) {
    target = in.reference->grid;
  } else {
    std::array<double, 3> s;
    for (int a = 0; a < 3; ++a) s[a] = p.spacing_mm.size() == 1 ? p.spacing_mm[0] : p.spacing_mm[a];
    target = respaced_grid(img.grid, s);
  }
  // Coarser axes are smoothed first so the new samples do not alias: the Gaussian that takes the old
  // voxel's width (sigma ~ spacing/2) to the new one's.
  const Image* source = &img;
  Image blurred;
  if (p.antialias) {
    std::array<double, 3> sigma{0, 0, 0};
    bool any = false;
    for (int a = 0; a < 3; ++a) {
      const double s_new = target.spacing[a], s_old = img.grid.spacing[a];
      if (s_new > s_old * (1 + 1e-6)) sigma[a] = 0.5 * std::sqrt(s_new * s_new - s_old * s_old), any = true;
    }
    if (any) {
      blurred = gaussian_blur(img, sigma);
      source = &blurred;
    }
  }
  return {std::make_shared<Image>(warp_image(*source, target, Transform(), interpolation_from_name(p.interpolation), 0.0f))};
}

NodeType resample_node() {
  return NodeSpec<ResampleIn, ResampleOut, ResampleParams>("image.resample", 1)
      .doc("Resamples an image onto a new spacing over the same extent, or onto a reference image's grid "
           "(world positions are kept; no registration).")
      .input("image", &ResampleIn::image, "image to resample")
      .optional_input("reference", &ResampleIn::reference, "resample onto this image's grid")
      .output("resampled", &ResampleOut::resampled, "the resampled image")
      .param("spacing_mm", &ResampleParams::spacing_mm, "mm", in_range(0.01, 100.0),
             "new spacing: one value (isotropic) or three (x, y, z); empty with a reference")
      .choice("interpolation", &ResampleParams::interpolation, {"linear", "cubic"}, "trilinear or cubic B-spline")
      .param("antialias", &ResampleParams::antialias, "", any_value(),
             "Gaussian-smooth axes that get coarser before sampling")
      .check([](const ResampleParams& p) -> std::pair<std::string, std::string> {
        if (p.spacing_mm.size() > 3 || p.spacing_mm.size() == 2)
          return {"spacing_mm has " + std::to_string(p.spacing_mm.size()) + " values",
                  "give one value (isotropic) or three (x, y, z)"};
        return {"", ""};
      })
      .run(&resample_run);
}

}  // namespace mf::nodes::image
