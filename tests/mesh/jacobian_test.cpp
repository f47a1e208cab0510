// Tests of nodes/mesh/jacobian: corner Jacobians, scaled Jacobian, Jacobian ratio and volume.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/mesh/jacobian.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

const std::vector<Point3> kCube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
// VTK's positive wedge: the (0,1,2) triangle is clockwise seen from (3,4,5).
const std::vector<Point3> kWedge = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}};
const std::vector<Point3> kTet = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// Outward face lists of VTK 9.1 (vtkHexahedron/vtkWedge/vtkTetra::GetFaceArray), printed from VTK.
const std::vector<std::vector<int>> kHexFaces = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};
const std::vector<std::vector<int>> kWedgeFaces = {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}};
const std::vector<std::vector<int>> kTetFaces = {{0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 2, 1}};

std::vector<Point3> transformed(const std::vector<Point3>& p, const double (&a)[3][3], const Point3& t) {
  std::vector<Point3> out;
  for (const auto& x : p) {
    Point3 y = t;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) y[r] += a[r][c] * x[c];
    out.push_back(y);
  }
  return out;
}

// Volume by the divergence theorem over VTK's outward faces (fan triangles): positive exactly when the
// element is oriented as VTK defines.
double face_volume(const std::vector<Point3>& p, const std::vector<std::vector<int>>& faces) {
  double v = 0;
  for (const auto& f : faces)
    for (std::size_t t = 1; t + 1 < f.size(); ++t) {
      const auto &a = p[f[0]], &b = p[f[t]], &c = p[f[t + 1]];
      v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
  return v / 6;
}

}  // namespace

TEST_CASE("the unit cube, VTK's right wedge and the unit tetrahedron have unit corner jacobians", "[jacobian]") {
  for (auto [type, points, volume] : {std::tuple{CellType::Hexahedron, kCube, 1.0}, std::tuple{CellType::Wedge, kWedge, 0.5},
                                      std::tuple{CellType::Tetra, kTet, 1.0 / 6}}) {
    INFO(cell_type_name(type));
    auto cj = corner_jacobians(type, points);
    REQUIRE(cj.count == cell_node_count(type));
    for (int i = 0; i < cj.count; ++i) CHECK(cj.det[i] == Approx(1.0));
    auto q = element_quality(type, points);
    CHECK(q.min_det == Approx(1.0));
    CHECK(q.jacobian_ratio == Approx(1.0));
    CHECK(q.volume == Approx(volume));
  }
  CHECK(element_quality(CellType::Hexahedron, kCube).scaled_jacobian == Approx(1.0));
}

TEST_CASE("ideal elements have a scaled jacobian of 1", "[jacobian]") {
  const double h = std::sqrt(3.0) / 2;
  const std::vector<Point3> prism = {{0, 0, 0}, {0.5, h, 0}, {1, 0, 0}, {0, 0, 1}, {0.5, h, 1}, {1, 0, 1}};
  CHECK(element_quality(CellType::Wedge, prism).scaled_jacobian == Approx(1.0));
  const std::vector<Point3> regular = {{1, 1, 1}, {-1, 1, -1}, {1, -1, -1}, {-1, -1, 1}};
  auto q = element_quality(CellType::Tetra, regular);
  CHECK(q.scaled_jacobian == Approx(1.0));
  CHECK(q.volume == Approx(8.0 / 3));
  // The right wedge's 45-degree corners: sin(45) * 2 / sqrt(3).
  CHECK(element_quality(CellType::Wedge, kWedge).scaled_jacobian == Approx(std::sqrt(0.5) * 2 / std::sqrt(3.0)));
}

TEST_CASE("mirrored elements have negative corner jacobians and volume", "[jacobian]") {
  const double mirror[3][3] = {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (auto [type, points] : {std::pair{CellType::Hexahedron, kCube}, std::pair{CellType::Wedge, kWedge}, std::pair{CellType::Tetra, kTet}}) {
    INFO(cell_type_name(type));
    auto q = element_quality(type, transformed(points, mirror, {0, 0, 0}));
    CHECK(q.max_det < 0);
    CHECK(q.volume < 0);
    CHECK(q.scaled_jacobian < 0);
    CHECK(q.jacobian_ratio == Approx(-1.0));
  }
}

TEST_CASE("an affine map multiplies corner jacobians and volume by its determinant", "[jacobian]") {
  const double a[3][3] = {{2, 0.5, 0}, {0, 3, 0.25}, {0.1, 0, 1}};
  const double det = 2 * (3 * 1 - 0.25 * 0) - 0.5 * (0 * 1 - 0.25 * 0.1) + 0;
  for (auto [type, points, volume] : {std::tuple{CellType::Hexahedron, kCube, 1.0}, std::tuple{CellType::Wedge, kWedge, 0.5},
                                      std::tuple{CellType::Tetra, kTet, 1.0 / 6}}) {
    INFO(cell_type_name(type));
    auto moved = transformed(points, a, {5, -2, 7});
    auto cj = corner_jacobians(type, moved);
    for (int i = 0; i < cj.count; ++i) CHECK(cj.det[i] == Approx(det));
    auto q = element_quality(type, moved);
    CHECK(q.volume == Approx(det * volume));
    CHECK(q.jacobian_ratio == Approx(1.0));
    CHECK(q.scaled_jacobian > 0);
    CHECK(q.scaled_jacobian < element_quality(type, points).scaled_jacobian);
  }
}

TEST_CASE("a hexahedron with a corner pushed through the opposite face is inverted at that corner", "[jacobian]") {
  auto hex = kCube;
  hex[6] = {0.2, 0.2, 0.2};
  auto cj = corner_jacobians(CellType::Hexahedron, hex);
  CHECK(cj.det[6] < 0);
  CHECK(cj.det[0] > 0);
  auto q = element_quality(CellType::Hexahedron, hex);
  CHECK(q.min_det < 0);
  CHECK(q.jacobian_ratio < 0);
}

TEST_CASE("the orientation convention agrees with VTK's outward face lists", "[jacobian]") {
  const double a[3][3] = {{1.5, 0.2, -0.1}, {0.3, 0.9, 0.4}, {-0.2, 0.1, 2.0}};  // det > 0
  for (auto [type, points, faces] : {std::tuple{CellType::Hexahedron, kCube, kHexFaces}, std::tuple{CellType::Wedge, kWedge, kWedgeFaces},
                                     std::tuple{CellType::Tetra, kTet, kTetFaces}}) {
    INFO(cell_type_name(type));
    auto moved = transformed(points, a, {1, 2, 3});
    CHECK(face_volume(moved, faces) > 0);
    CHECK(element_volume(type, moved) == Approx(face_volume(moved, faces)));
    CHECK(element_quality(type, moved).min_det > 0);
  }
  // A trilinear hexahedron with a twisted top: the divergence volume with triangulated faces is not
  // exact, but both agree in sign and closely in value.
  auto twisted = kCube;
  twisted[6] = {1.3, 1.1, 1.2};
  CHECK(element_volume(CellType::Hexahedron, twisted) == Approx(face_volume(twisted, kHexFaces)).epsilon(0.05));
}

TEST_CASE("mesh quality covers every cell and leaves surface cells at zero", "[jacobian]") {
  Mesh m;
  m.points = kCube;
  m.add_cell(CellType::Hexahedron, {0, 1, 2, 3, 4, 5, 6, 7});
  m.add_cell(CellType::Quad, {0, 1, 2, 3});
  m.add_cell(CellType::Tetra, {0, 1, 3, 4});
  auto q = mesh_quality(m);
  REQUIRE(q.size() == 3);
  CHECK(q[0].volume == Approx(1.0));
  CHECK(q[1].min_det == 0);
  CHECK(q[1].volume == 0);
  CHECK(q[2].volume == Approx(1.0 / 6));
}
