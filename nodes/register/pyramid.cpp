#include "nodes/register/pyramid.h"

#include <cmath>

#include "nodes/image/gaussian.h"
#include "nodes/image/interpolate.h"
#include "nodes/image/resample.h"

namespace mf::nodes::registration {

std::vector<std::shared_ptr<const Image>> gaussian_pyramid(const std::shared_ptr<const Image>& image, int levels) {
  std::vector<std::shared_ptr<const Image>> out(static_cast<std::size_t>(levels));
  out.back() = image;
  const Grid& g = image->grid;
  for (int l = 0; l + 1 < levels; ++l) {
    const double factor = std::ldexp(1.0, levels - 1 - l);
    std::array<double, 3> spacing, sigma;
    for (int a = 0; a < 3; ++a) {
      spacing[a] = g.spacing[a] * (g.dims[a] > 1 ? factor : 1);
      sigma[a] = 0.5 * std::sqrt(std::max(0.0, spacing[a] * spacing[a] - g.spacing[a] * g.spacing[a]));
    }
    // From the full-resolution image: smoothing the next finer level instead saved only 0.02 s at
    // 256x256x160, and it moves the affine's result.
    const Image blurred = gaussian_blur(*image, sigma);
    out[l] = std::make_shared<Image>(
        warp_image(blurred, nodes::image::respaced_grid(g, spacing), Transform(), Interpolation::Linear, 0.0f));
  }
  return out;
}

}  // namespace mf::nodes::registration
