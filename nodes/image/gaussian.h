// Separable Gaussian smoothing in millimetres (a shared kernel for smoothing, Catte regularisation and pyramids).
#pragma once
#include <array>

#include "nodes/types/image.h"

namespace mf {

/// Blurs `in` with a Gaussian of standard deviation `sigma_mm` along each axis (converted to voxels by the
/// spacing; axes of one voxel are left alone). Kernel truncated at 3 sigma, borders replicated.
/// `sigma_mm` <= 0 on an axis leaves that axis unsmoothed. Parallel over rows (TBB seam).
Image gaussian_blur(const Image& in, const std::array<double, 3>& sigma_mm);
inline Image gaussian_blur(const Image& in, double sigma_mm) { return gaussian_blur(in, {sigma_mm, sigma_mm, sigma_mm}); }

/// The same into caller-owned buffers (each grid.voxel_count() floats; `dst` may not alias `src`), for loops
/// that blur once per iteration and should not allocate.
void gaussian_blur(const float* src, float* dst, float* tmp, const Grid& grid, const std::array<double, 3>& sigma_mm);

}  // namespace mf
