// Closest points on a triangle surface: the exact point-triangle projection (Ericson, Real-Time Collision
// Detection, 5.1.5) over a uniform grid of triangle buckets searched in growing shells, so a query costs a
// few dozen triangles instead of all of them. Shared by the nodes that fit meshes to surfaces.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

using Point = std::array<double, 3>;

/// The closest point of triangle (a, b, c) to p.
Point closest_point_on_triangle(const Point& p, const Point& a, const Point& b, const Point& c);

class SurfaceLocator {
 public:
  struct Hit {
    Point point;               ///< the closest surface point, world mm
    double distance = 0;       ///< |p - point|, mm
    std::int64_t triangle = -1;
  };
  /// Throws mf::Error if the surface has no triangle or a triangle names a missing vertex. Keeps a
  /// reference: `surface` must outlive the locator.
  explicit SurfaceLocator(const Surface& surface);
  /// The closest point of the surface to p (any p, inside or outside the surface's bounding box).
  Hit closest(const Point& p) const;

 private:
  std::int64_t cell_of(int axis, double x) const;
  const Surface& surface_;
  Point lower_{}, cell_{};
  std::array<std::int64_t, 3> dims_{};
  std::vector<std::int64_t> start_, triangles_;  ///< CSR buckets: cell -> triangle ids
};

}  // namespace mf::nodes::mesh
