// Cross-check of nodes/mesh/jacobian (through mesh.quality) against VTK 9.1's vtkMeshQuality (Verdict) on
// seeded random hexahedra and tetrahedra. VTK 9.1 has no wedge measures and no Jacobian ratio: wedges are
// tested on hand-built cases in tests/mesh/quality_test.cpp, and the ratio's numerator (the smallest corner
// Jacobian) is checked here through Verdict's hexahedron Jacobian (the minimum over corners and centre).
#include <catch2/catch.hpp>

#include <vtkHexahedron.h>
#include <vtkMeshQuality.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkTetra.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "nodes/mesh/quality.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

using Point = std::array<double, 3>;

template <class Cell>
void set_points(Cell& cell, const std::vector<Point>& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    cell.GetPointIds()->SetId(static_cast<vtkIdType>(i), static_cast<vtkIdType>(i));
    cell.GetPoints()->SetPoint(static_cast<vtkIdType>(i), p[i].data());
  }
}

double det3(const Point& a, const Point& b, const Point& c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// Verdict also evaluates a hexahedron at its centre: the trilinear map's derivatives there are the
// averaged edge vectors along each axis. Returns {det, scaled det}.
std::pair<double, double> hex_centre(const std::vector<Point>& p) {
  Point dr{}, ds{}, dt{};
  const int sign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
  for (int a = 0; a < 8; ++a)
    for (int k = 0; k < 3; ++k) {
      dr[k] += sign[a][0] * p[a][k] / 4;
      ds[k] += sign[a][1] * p[a][k] / 4;
      dt[k] += sign[a][2] * p[a][k] / 4;
    }
  const auto len = [](const Point& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  const double det = det3(dr, ds, dt);
  return {det, det / (len(dr) * len(ds) * len(dt))};
}

struct Measured {
  double min_det, jr, scaled;
};

Measured ours(CellType type, const std::vector<Point>& p) {
  Mesh m;
  m.points = p;
  std::vector<std::int64_t> ids(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) ids[i] = static_cast<std::int64_t>(i);
  m.add_cell(type, ids);
  const auto out = quality_run({std::make_shared<Mesh>(m), nullptr}, {}, null_context());
  auto get = [&](const char* name) {
    for (const auto& a : out.mesh->cell_data)
      if (a.name == name) return a.values[0];
    return std::nan("");
  };
  return {get("min_det"), get("jacobian_ratio"), get("scaled_jacobian")};
}

}  // namespace

TEST_CASE("hexahedron corner and scaled jacobians agree with vtkMeshQuality on random hexahedra", "[mesh][vtk]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), scale(0.5, 3.0);
  const std::vector<Point> cube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  int compared = 0, low_jr = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Point s = {scale(rng), scale(rng), scale(rng)};
    std::vector<Point> p = cube;
    for (auto& x : p)
      for (int k = 0; k < 3; ++k) x[k] = s[k] * (x[k] + jitter(rng));
    vtkNew<vtkHexahedron> hex;
    set_points(*hex, p);
    const double vtk_jacobian = vtkMeshQuality::HexJacobian(hex);
    const double vtk_scaled = vtkMeshQuality::HexScaledJacobian(hex);
    const auto mine = ours(CellType::Hexahedron, p);
    const auto [centre_det, centre_scaled] = hex_centre(p);
    INFO("trial " << trial);
    CHECK(vtk_jacobian == Approx(std::min(mine.min_det, centre_det)).epsilon(1e-9).margin(1e-12));
    CHECK(vtk_scaled == Approx(std::min(mine.scaled, centre_scaled)).epsilon(1e-9).margin(1e-12));
    compared += mine.min_det < centre_det;
    low_jr += mine.jr < 0.6;
  }
  CHECK(compared > 100);  // most random hexahedra have their smallest Jacobian at a corner
  CHECK(low_jr > 10);     // and the sample is far from parallelepipeds
}

TEST_CASE("tetrahedron jacobian and scaled jacobian agree with vtkMeshQuality (inverted: same sign, never less negative)", "[mesh][vtk]") {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> coordinate(-2, 2);
  int inverted = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Point> p(4);
    for (auto& x : p)
      for (auto& c : x) c = coordinate(rng);
    vtkNew<vtkTetra> tet;
    set_points(*tet, p);
    const auto mine = ours(CellType::Tetra, p);
    INFO("trial " << trial);
    CHECK(vtkMeshQuality::TetJacobian(tet) == Approx(mine.min_det).epsilon(1e-9).margin(1e-12));
    const double vtk_scaled = vtkMeshQuality::TetScaledJacobian(tet);
    if (mine.min_det > 0) {
      CHECK(vtk_scaled == Approx(mine.scaled).epsilon(1e-9).margin(1e-12));
    } else {
      // Verdict divides by the largest corner edge product whatever the sign; ours is the smallest
      // normalised corner value, as for hexahedra (Verdict's hexahedron measure does the same), so an
      // inverted tetrahedron reads at least as negative here
      CHECK(vtk_scaled < 0);
      CHECK(mine.scaled <= vtk_scaled + 1e-12);
      ++inverted;
    }
  }
  CHECK(inverted > 50);
}
