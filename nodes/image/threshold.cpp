#include "nodes/image/threshold.h"

namespace mf::nodes::image {

ThresholdOut threshold_run(const ThresholdIn& in, const ThresholdParams& p, const Context&) {
  auto mask = std::make_shared<Image>(in.image->grid);
  for (std::size_t v = 0; v < mask->data.size(); ++v) {
    const double x = in.image->data[v];
    mask->data[v] = x >= p.lower && x <= p.upper ? 1.0f : 0.0f;
  }
  return {mask};
}

NodeType threshold_node() {
  return NodeSpec<ThresholdIn, ThresholdOut, ThresholdParams>("image.threshold", 1)
      .doc("1 where lower <= intensity <= upper, else 0 (e.g. a CT bone mask: lower 300).")
      .input("image", &ThresholdIn::image, "image to threshold")
      .output("mask", &ThresholdOut::mask, "binary mask on the image's grid")
      .param("lower", &ThresholdParams::lower, "intensity", any_value(), "lowest intensity inside (default: none)")
      .param("upper", &ThresholdParams::upper, "intensity", any_value(), "highest intensity inside (default: none)")
      .check([](const ThresholdParams& p) -> std::pair<std::string, std::string> {
        if (p.lower > p.upper) return {"lower is above upper", "swap them, or drop one to leave that side open"};
        return {"", ""};
      })
      .run(&threshold_run);
}

}  // namespace mf::nodes::image
