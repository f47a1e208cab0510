// Gaussian image pyramids for coarse-to-fine registration.
#pragma once
#include <memory>
#include <vector>

#include "nodes/types/image.h"

namespace mf::nodes::registration {

/// `levels` images, coarsest first: level l is smoothed (Gaussian sigma = 0.5 x the new spacing, over the
/// old voxel width) and resampled at 2^(levels-1-l) x the spacing on every axis of more than one voxel,
/// over the same extent (as elastix's recursive Gaussian pyramid). The last level is `image` itself, not a
/// copy.
std::vector<std::shared_ptr<const Image>> gaussian_pyramid(const std::shared_ptr<const Image>& image, int levels);

}  // namespace mf::nodes::registration
