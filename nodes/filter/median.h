// filter.median: 3x3 (2D) / 3x3x3 (3D) median, optionally only above a noise threshold (thesis 3.3.5).
#pragma once
#include <memory>

#include "framework/node_spec.h"
#include "nodes/types/image.h"

namespace mf::nodes::filter {

struct MedianIn { std::shared_ptr<const Image> image; };
struct MedianOut { std::shared_ptr<const Image> filtered; };
struct MedianParams {
  double threshold = 0.0;    ///< filter only when noise_sigma > threshold; <= 0 = always filter
  double noise_sigma = 0.0;  ///< bind it to the noise estimate
  double apply = 1.0;        ///< 0 = pass through; bind it to a decision, e.g. the optimiser's `median`
};

MedianOut median_run(const MedianIn& in, const MedianParams& p, const Context& ctx);
NodeType median_node();

/// The median of the in-image 3^d neighbourhood of every voxel (the upper median where the border leaves an
/// even count).
Image median3(const Image& in);

}  // namespace mf::nodes::filter
