#include "nodes/mesh/jacobian.h"

#include <algorithm>
#include <cmath>

#include "framework/error.h"

namespace mf::nodes::mesh {

namespace {

// For each corner, its three neighbours in the order that gives a positive determinant for a
// positively oriented element in VTK node order.
constexpr int kHexCorners[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                   {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
constexpr int kWedgeCorners[6][3] = {{2, 1, 3}, {0, 2, 4}, {1, 0, 5}, {4, 5, 0}, {5, 3, 1}, {3, 4, 2}};
constexpr int kTetCorners[4][3] = {{1, 2, 3}, {2, 0, 3}, {0, 1, 3}, {0, 2, 1}};

// Verdict's normalisation: a scaled Jacobian of 1 for the ideal element (equilateral wedge
// triangle, regular tetrahedron).
const double kWedgeFactor = 2.0 / std::sqrt(3.0);
const double kTetFactor = std::sqrt(2.0);

Point3 sub(const Point3& a, const Point3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Point3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
double det3(const Point3& a, const Point3& b, const Point3& c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

void check_count(CellType type, std::span<const Point3> corners) {
  if (static_cast<int>(corners.size()) != cell_node_count(type))
    throw Error(std::string("a ") + cell_type_name(type) + " needs " + std::to_string(cell_node_count(type)) +
                    " corners, got " + std::to_string(corners.size()),
                "this is a bug in the caller");
}

template <int N>
CornerJacobians corners_from(const int (&table)[N][3], std::span<const Point3> p, double factor) {
  CornerJacobians out;
  out.count = N;
  for (int i = 0; i < N; ++i) {
    auto a = sub(p[table[i][0]], p[i]);
    auto b = sub(p[table[i][1]], p[i]);
    auto c = sub(p[table[i][2]], p[i]);
    out.det[i] = det3(a, b, c);
    double lengths = norm(a) * norm(b) * norm(c);
    out.scaled[i] = lengths > 0 ? factor * out.det[i] / lengths : 0.0;
  }
  return out;
}

// Gauss points on [0, 1], two per axis: exact for the polynomial degree of trilinear determinants.
const double kGauss[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};

double hex_volume(std::span<const Point3> p) {
  double volume = 0;
  for (double r : kGauss)
    for (double s : kGauss)
      for (double t : kGauss) {
        // Derivatives of the VTK trilinear shape functions (node a at corner (ra, sa, ta)).
        constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                       {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
        Point3 dr{}, ds{}, dt{};
        for (int a = 0; a < 8; ++a) {
          double fr = kCorner[a][0] ? r : 1 - r, fs = kCorner[a][1] ? s : 1 - s, ft = kCorner[a][2] ? t : 1 - t;
          double gr = kCorner[a][0] ? 1 : -1, gs = kCorner[a][1] ? 1 : -1, gt = kCorner[a][2] ? 1 : -1;
          for (int k = 0; k < 3; ++k) {
            dr[k] += gr * fs * ft * p[a][k];
            ds[k] += fr * gs * ft * p[a][k];
            dt[k] += fr * fs * gt * p[a][k];
          }
        }
        volume += 0.125 * det3(dr, ds, dt);
      }
  return volume;
}

double wedge_volume(std::span<const Point3> p) {
  // Isoparametric wedge on the triangle (0,0),(1,0),(0,1) x [0,1] with the base counter-clockwise,
  // i.e. VTK nodes (0,2,1) below and (3,5,4) above. The determinant is linear in (r, s) (one
  // centroid point is exact) and quadratic in t (two Gauss points are exact).
  const Point3 b0 = p[0], b1 = p[2], b2 = p[1], t0 = p[3], t1 = p[5], t2 = p[4];
  const double r = 1.0 / 3.0, s = 1.0 / 3.0;
  double volume = 0;
  for (double t : kGauss) {
    Point3 dr{}, ds{}, dt{};
    for (int k = 0; k < 3; ++k) {
      dr[k] = (b1[k] - b0[k]) * (1 - t) + (t1[k] - t0[k]) * t;
      ds[k] = (b2[k] - b0[k]) * (1 - t) + (t2[k] - t0[k]) * t;
      dt[k] = (1 - r - s) * (t0[k] - b0[k]) + r * (t1[k] - b1[k]) + s * (t2[k] - b2[k]);
    }
    volume += 0.5 * 0.5 * det3(dr, ds, dt);  // triangle area 1/2, Gauss weight 1/2
  }
  return volume;
}

}  // namespace

bool is_solid(CellType type) {
  return type == CellType::Hexahedron || type == CellType::Wedge || type == CellType::Tetra;
}

std::span<const int[3]> corner_neighbours(CellType type) {
  switch (type) {
    case CellType::Hexahedron: return kHexCorners;
    case CellType::Wedge: return kWedgeCorners;
    case CellType::Tetra: return kTetCorners;
    default: return {};
  }
}

CornerJacobians corner_jacobians(CellType type, std::span<const Point3> corners) {
  check_count(type, corners);
  switch (type) {
    case CellType::Hexahedron: return corners_from(kHexCorners, corners, 1.0);
    case CellType::Wedge: return corners_from(kWedgeCorners, corners, kWedgeFactor);
    case CellType::Tetra: return corners_from(kTetCorners, corners, kTetFactor);
    default: return {};
  }
}

double element_volume(CellType type, std::span<const Point3> corners) {
  check_count(type, corners);
  switch (type) {
    case CellType::Hexahedron: return hex_volume(corners);
    case CellType::Wedge: return wedge_volume(corners);
    case CellType::Tetra:
      return det3(sub(corners[1], corners[0]), sub(corners[2], corners[0]), sub(corners[3], corners[0])) / 6.0;
    default: return 0.0;
  }
}

ElementQuality element_quality(CellType type, std::span<const Point3> corners) {
  ElementQuality q;
  auto cj = corner_jacobians(type, corners);
  if (cj.count == 0) return q;
  q.min_det = *std::min_element(cj.det.begin(), cj.det.begin() + cj.count);
  q.max_det = *std::max_element(cj.det.begin(), cj.det.begin() + cj.count);
  q.scaled_jacobian = *std::min_element(cj.scaled.begin(), cj.scaled.begin() + cj.count);
  double max_abs = std::max(std::abs(q.min_det), std::abs(q.max_det));
  q.jacobian_ratio = max_abs > 0 ? q.min_det / max_abs : 0.0;
  q.volume = element_volume(type, corners);
  return q;
}

std::vector<ElementQuality> mesh_quality(const Mesh& mesh) {
  std::vector<ElementQuality> out(mesh.cell_count());
  std::vector<Point3> corners;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    if (!is_solid(mesh.cell_types[c])) continue;
    corners.clear();
    for (auto i = mesh.offsets[c]; i < mesh.offsets[c + 1]; ++i) corners.push_back(mesh.points[mesh.connectivity[i]]);
    out[c] = element_quality(mesh.cell_types[c], corners);
  }
  return out;
}

}  // namespace mf::nodes::mesh
