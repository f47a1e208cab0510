// An example plugin: one node type, example.threshold, registered through the plugin entry points.
#include "framework/plugin.h"
#include "framework/registry.h"
#include "nodes/types/image.h"

namespace {

struct ThresholdIn { std::shared_ptr<const mf::Image> image; };
struct ThresholdOut { std::shared_ptr<const mf::Image> mask; };
struct ThresholdParams {
  double level = 0.0;
  bool above = true;  ///< mask = image > level (else image < level)
};

ThresholdOut threshold_run(const ThresholdIn& in, const ThresholdParams& p, const mf::Context&) {
  auto out = std::make_shared<mf::Image>(in.image->grid);
  const float level = static_cast<float>(p.level);
  const auto& src = in.image->data;
  mf::parallel_for(0, static_cast<std::int64_t>(src.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) out->data[v] = (p.above ? src[v] > level : src[v] < level) ? 1.0f : 0.0f;
  });
  return {out};
}

}  // namespace

MORPHFLOW_PLUGIN_EXPORT int morphflow_plugin_abi() { return mf::kPluginAbi; }

MORPHFLOW_PLUGIN_EXPORT void morphflow_register_plugin(mf::Registry* registry) {
  registry->add(mf::NodeSpec<ThresholdIn, ThresholdOut, ThresholdParams>("example.threshold", 1)
                    .doc("Binary mask of the voxels above (or below) a level: 1 inside, 0 outside. Shipped as a plugin "
                         "to show how an out-of-tree node library registers itself.")
                    .input("image", &ThresholdIn::image, "image to threshold")
                    .output("mask", &ThresholdOut::mask, "1 where the test holds, else 0")
                    .param("level", &ThresholdParams::level, "intensity", mf::any_value(), "threshold level")
                    .param("above", &ThresholdParams::above, "", mf::any_value(), "true: image > level; false: image < level")
                    .run(&threshold_run));
}
