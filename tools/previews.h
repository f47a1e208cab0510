// Pictures of the built-in value types for the HTML report: an image's (and a field's magnitude) three
// orthogonal mid slices, and a mesh's boundary outlines over an image's mid slices.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "framework/html_report.h"

namespace mf {

/// Previewers for "image" and "field", and the "mesh" over "image" overlay.
Previews builtin_previews();

/// The three orthogonal mid slices (axial k, coronal j, sagittal i) of a scalar volume, windowed to its
/// 1st-99th percentile, superior/anterior up; `values` x fastest on `dims`, `spacing` in mm.
std::vector<Picture> mid_slices(const std::vector<float>& values, const std::array<std::int64_t, 3>& dims,
                                const std::array<double, 3>& spacing, const std::string& what);

}  // namespace mf
