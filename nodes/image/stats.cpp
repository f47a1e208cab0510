#include "nodes/image/stats.h"

#include <cmath>
#include <limits>

namespace mf::nodes::image {

StatsOut stats_run(const StatsIn& in, const StatsParams&, const Context&) {
  const Image& img = *in.image;
  if (in.mask) require_same_grid(in.mask->grid, img.grid, "input 'mask'", "input 'image'");
  double sum = 0, sum2 = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::int64_t n = 0;
  for (std::size_t v = 0; v < img.data.size(); ++v) {
    if (in.mask && in.mask->data[v] <= 0.5f) continue;
    double x = img.data[v];
    sum += x;
    sum2 += x * x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    ++n;
  }
  if (n == 0) throw Error("the mask selects no voxel", "a mask voxel counts when its value is above 0.5");
  double mean = sum / n;
  auto out = std::make_shared<Scalars>();
  out->set("mean", mean, "intensity")
      .set("sd", std::sqrt(std::max(0.0, sum2 / n - mean * mean)), "intensity")
      .set("min", lo, "intensity")
      .set("max", hi, "intensity")
      .set("voxels", static_cast<double>(n));
  return {out};
}

NodeType stats_node() {
  return NodeSpec<StatsIn, StatsOut, StatsParams>("image.stats", 1)
      .doc("Mean, standard deviation, minimum, maximum and voxel count of an image, over the whole image or "
           "inside a mask (voxels above 0.5).")
      .input("image", &StatsIn::image, "image to measure")
      .optional_input("mask", &StatsIn::mask, "optional mask on the same grid")
      .output("stats", &StatsOut::stats, "mean, sd, min, max (intensity), voxels")
      .run(&stats_run);
}

}  // namespace mf::nodes::image
