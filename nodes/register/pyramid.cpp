#include "nodes/register/pyramid.h"

#include <cmath>

#include "nodes/image/gaussian.h"
#include "nodes/image/interpolate.h"
#include "nodes/image/resample.h"

namespace mf::nodes::registration {

std::vector<Image> gaussian_pyramid(const Image& image, int levels) {
  std::vector<Image> out;
  for (int l = 0; l < levels; ++l) {
    const double factor = std::ldexp(1.0, levels - 1 - l);
    if (factor == 1) {
      out.push_back(image);
      continue;
    }
    std::array<double, 3> spacing, sigma;
    for (int a = 0; a < 3; ++a) {
      spacing[a] = image.grid.spacing[a] * (image.grid.dims[a] > 1 ? factor : 1);
      sigma[a] = 0.5 * std::sqrt(std::max(0.0, spacing[a] * spacing[a] - image.grid.spacing[a] * image.grid.spacing[a]));
    }
    const Image blurred = gaussian_blur(image, sigma);
    out.push_back(warp_image(blurred, nodes::image::respaced_grid(image.grid, spacing), Transform(), Interpolation::Linear, 0.0f));
  }
  return out;
}

}  // namespace mf::nodes::registration
