#include "nodes/image/register_image.h"

#include "framework/registry.h"
#include "nodes/image/arith.h"
#include "nodes/image/crop.h"
#include "nodes/image/isosurface.h"
#include "nodes/image/match_intensity.h"
#include "nodes/image/pad_common.h"
#include "nodes/image/phantom.h"
#include "nodes/image/resample.h"
#include "nodes/image/smooth.h"
#include "nodes/image/stats.h"
#include "nodes/image/threshold.h"
#include "nodes/image/warp.h"

namespace mf {

void register_image_nodes(Registry& r) {
  r.add(nodes::image::phantom_node());
  r.add(nodes::image::smooth_node());
  r.add(nodes::image::arith_node());
  r.add(nodes::image::stats_node());
  r.add(nodes::image::warp_node());
  r.add(nodes::image::resample_node());
  r.add(nodes::image::crop_node());
  r.add(nodes::image::pad_common_node());
  r.add(nodes::image::threshold_node());
  r.add(nodes::image::match_intensity_node());
  r.add(nodes::image::isosurface_node());
}

}  // namespace mf
