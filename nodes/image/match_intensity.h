// image.match_intensity: the moving image's intensities mapped onto the fixed image's, piecewise linearly
// between percentiles of their foregrounds (Nyul & Udupa 1999), so SAD compares two scanners' images.
#pragma once
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::image {

struct MatchIntensityIn { std::shared_ptr<const Image> moving, fixed, moving_mask, fixed_mask; };
struct MatchIntensityOut {
  std::shared_ptr<const Image> matched;
  std::shared_ptr<const Scalars> landmarks;
};
struct MatchIntensityParams {
  std::vector<double> percentiles{2, 10, 20, 30, 40, 50, 60, 70, 80, 90, 98};
};

/// Otsu's threshold (256 bins between the image's min and max): the foreground of a head image.
double otsu_threshold(const std::vector<float>& values);

MatchIntensityOut match_intensity_run(const MatchIntensityIn& in, const MatchIntensityParams& p, const Context& ctx);
NodeType match_intensity_node();

}  // namespace mf::nodes::image
