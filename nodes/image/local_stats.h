// Kernels shared by the image, denoise and eval domains: clipped box sums, thread-count-independent
// reductions, and robust value statistics (quantile, histogram mode).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace mf::nodes::image {

using Dims = std::array<std::int64_t, 3>;

/// Sum of `in` over the (2r+1)-wide window along every axis that has more than one voxel, clipped to the
/// image (no padding): the in-image neighbourhood sum of FCM_S, LMMSE and NLM patch distances.
std::vector<float> box_sum(const std::vector<float>& in, const Dims& dims, int radius_vox);

/// Number of in-image voxels of the same clipped window at voxel (i, j, k) (a product of per-axis counts).
std::vector<float> box_count(const Dims& dims, int radius_vox);

/// box_sum / box_count: the in-image window mean.
std::vector<float> box_mean(const std::vector<float>& in, const Dims& dims, int radius_vox);

/// Sums body(lo, hi) over fixed blocks of `block` items of [0, n), in parallel, then adds the block results
/// in block order, so the total is the same for every thread count (results must not depend on threads).
double ordered_sum(std::int64_t n, std::int64_t block, const std::function<double(std::int64_t, std::int64_t)>& body);

/// As ordered_sum for `width` sums at once: body(lo, hi, out) adds into out[0 .. width).
std::vector<double> ordered_sums(std::int64_t n, std::int64_t block, int width,
                                 const std::function<void(std::int64_t, std::int64_t, double*)>& body);

/// Value at quantile q in [0, 1] (nearest rank) of `values`, taken on at most `max_samples` evenly
/// strided samples so that large volumes stay cheap.
float quantile(const std::vector<float>& values, double q, std::size_t max_samples = 1u << 20);

/// Mode of the values in (0, q99): a 1000-bin histogram, then 200 finer bins over the modal bin +- 10 bins;
/// 0 when q99 is not positive. Exact zeros are left out: in a magnitude image (or a map of its local
/// moments) they are a zero-filled or masked background, never noise, and would otherwise be the mode.
double histogram_mode(const std::vector<float>& values);

}  // namespace mf::nodes::image
