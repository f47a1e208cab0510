// Closest point on a triangle surface (exact point-to-triangle distance, bounding-volume hierarchy) and
// its sign by the angle-weighted pseudo-normal (Baerentzen & Aanaes 2005).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

/// Where on a triangle (a, b, c) the closest point lies.
enum class TriangleFeature : std::uint8_t { Face, EdgeAB, EdgeBC, EdgeCA, VertexA, VertexB, VertexC };

struct TrianglePoint {
  std::array<double, 3> point{};
  TriangleFeature feature = TriangleFeature::Face;
};
/// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5); a
/// degenerate triangle is treated as its edges.
TrianglePoint closest_on_triangle(const std::array<double, 3>& p, const std::array<double, 3>& a,
                                  const std::array<double, 3>& b, const std::array<double, 3>& c);

struct SurfaceHit {
  double distance = 0;         ///< mm, >= 0
  double signed_distance = 0;  ///< +distance outside, -distance inside (by the pseudo-normal)
  std::array<double, 3> point{};
  std::int64_t triangle = -1;
};

/// A surface prepared for nearest-point queries (it keeps its own copy of the corners): a BVH of triangle
/// boxes (median split on the longest axis, 4 triangles a leaf), and pseudo-normals at faces, edges and
/// vertices. Queries are const and thread-safe. The sign is meaningful for a closed surface whose triangles' right-hand
/// normals point outwards; on an open or inconsistently oriented surface it is that of the nearest
/// feature's pseudo-normal.
class SurfaceLocator {
 public:
  /// Throws mf::Error for a surface without triangles or with a vertex index out of range.
  explicit SurfaceLocator(const Surface& surface);
  SurfaceHit nearest(const std::array<double, 3>& p) const;

 private:
  struct Node {
    std::array<double, 3> lo, hi;
    std::int32_t first = 0, count = 0;  ///< leaf: triangles order_[first .. first+count); inner: count 0
    std::int32_t left = -1, right = -1;
  };
  struct Item {
    std::array<double, 3> centroid;
    std::int32_t triangle;
  };
  /// Builds the subtree over items[first, first + count) into nodes_[id, id + its size) in pre-order.
  void build(std::int32_t id, std::int32_t first, std::int32_t count, std::vector<Item>& items);

  std::vector<Node> nodes_;
  std::vector<std::int32_t> order_;                       ///< BVH position -> triangle index
  std::vector<std::array<std::array<double, 3>, 3>> corners_;  ///< triangle corners in BVH order
  std::vector<std::array<std::int64_t, 3>> vertex_index_;      ///< triangle point indices in BVH order
  std::vector<std::array<double, 3>> face_normal_, vertex_normal_;
  std::vector<std::array<std::int32_t, 3>> edge_of_;  ///< per triangle: edges ab, bc, ca
  std::vector<std::array<double, 3>> edge_normal_;
};

}  // namespace mf::nodes::mesh
