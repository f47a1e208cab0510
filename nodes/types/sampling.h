// Sampling a transform on a coarser grid than the reference and interpolating onto it: a chain of many
// B-spline elements costs tens of evaluations per voxel, while its displacement varies on the scale of the
// finest control spacing, so a few samples per spacing and cubic interpolation lose almost nothing (the
// regbench 256x256x160 chain of 16 elements, 6.25 mm finest spacing, sampled every 3 mm: at most 0.035 mm
// and on average 0.001 mm from the exact field; trilinear from every 2 mm: 0.074 / 0.002 mm).
#pragma once
#include <vector>

#include "nodes/types/grid.h"
#include "nodes/types/image.h"
#include "nodes/types/transform.h"

namespace mf {

/// The grid over `reference`'s extent and orientation with spacing at most `spacing_mm` per axis, its first
/// and last voxels on the reference's first and last (so interpolation reaches every reference voxel).
/// Axes of one voxel, and axes already finer than `spacing_mm`, keep the reference's sampling.
Grid sampling_grid(const Grid& reference, double spacing_mm);

/// `data` (`components` values per voxel of `coarse`) interpolated at every voxel of `fine`, which must lie
/// within `coarse` (as sampling_grid's does), by separable Catmull-Rom cubics (continued linearly beyond
/// the ends, so linear data are reproduced exactly). Parallel over rows.
std::vector<float> upsample(const Grid& coarse, const std::vector<float>& data, int components, const Grid& fine);

/// T(x) - x on `grid`: exact on sampling_grid(grid, spacing_mm) and cubic between; exact at every
/// voxel when spacing_mm <= 0 or the grid is already that coarse.
Field sampled_field(const Transform& t, const Grid& grid, double spacing_mm);

}  // namespace mf
