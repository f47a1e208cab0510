// Rician magnitude noise and its bias: the synthetic noise model and the bias correction of thesis 3.3.
#pragma once
#include <cstdint>

#include "nodes/types/image.h"

namespace mf::nodes::denoise {

/// |A e^{i phase} + n1 + i n2| with n1, n2 ~ N(0, sigma^2) at every voxel, A = `truth` (thesis eqs. 3.13-3.15).
/// The noise at a voxel depends only on (seed, voxel index), never on threads or chunking.
Image add_rician_noise(const Image& truth, double sigma, std::uint64_t seed, double phase_rad = 0.0);

/// sqrt(max(I^2 - 2 sigma^2, 0)) (thesis eq. 3.16 with the absolute value replaced by a clamp).
/// Why the clamp: where I^2 < 2 sigma^2 (background, dark tissue) the true amplitude is close to 0, and
/// |I^2 - 2 sigma^2| would map those voxels to values up to sqrt(2) sigma, turning a dark background into a
/// bright one; the clamp maps them to 0 and leaves every brighter voxel the same as the thesis formula.
Image bias_correct(const Image& in, double sigma);

/// Two independent standard normal deviates for (seed, index): splitmix64 then Box-Muller.
void normal_pair(std::uint64_t seed, std::uint64_t index, double& z1, double& z2);

}  // namespace mf::nodes::denoise
