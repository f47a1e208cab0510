// One semi-implicit AOS step of scalar nonlinear diffusion (Weickert, ter Haar Romeny & Viergever 1998).
#pragma once
#include "nodes/types/grid.h"

namespace mf::nodes::denoise {

/// O = (1/d) sum_a (Id - d h A_a)^-1 I over the d axes with more than one voxel, where A_a is the 1D diffusion
/// along axis a with face conductances (g_p + g_q) / 2 / h_a^2 and no flux through the ends. Each 1D system
/// is tridiagonal and diagonally dominant (Thomas algorithm); every (Id - d h A_a)^-1 has non-negative entries
/// and unit row and column sums, so the step keeps the maximum principle and the mean for any h > 0.
/// Lines along y and z are solved in batches of adjacent x so the inner loops run over contiguous memory.
/// I, g and O have grid.voxel_count() values; O must not alias I. Deterministic for any thread count.
void aos_step(const float* I, const float* g, float* O, const Grid& grid, double h);

}  // namespace mf::nodes::denoise
