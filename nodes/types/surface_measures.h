// Whole-surface measures of a triangle surface: area, enclosed volume, open edges, connected components.
#pragma once
#include <cstdint>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf {

/// Total triangle area, mm^2.
double surface_area(const Surface& s);
/// Signed volume enclosed (divergence theorem, sum of a . (b x c) / 6): positive when a closed surface's
/// right-hand normals point outwards; mm^3.
double enclosed_volume(const Surface& s);
/// Edges used by other than exactly two triangles (0 for a closed manifold surface).
std::int64_t open_edges(const Surface& s);
/// Component of every triangle (triangles sharing a point are connected), numbered 0.. in order of first
/// appearance; `count` receives the number of components.
std::vector<std::int32_t> triangle_components(const Surface& s, std::int32_t& count);
/// The surface made of the listed triangles only, its points renumbered in order of first use.
Surface keep_triangles(const Surface& s, const std::vector<std::int64_t>& triangles);

}  // namespace mf
