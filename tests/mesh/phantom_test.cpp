// mesh.phantom: the generated atlas mesh is valid, closed, seeded and as large as asked.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/mesh/boundary.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/mesh/phantom.h"
#include "nodes/types/surface_measures.h"

using namespace mf;
using namespace mf::nodes::mesh;

TEST_CASE("the phantom is an O-grid of cells^3 + 6 cells^2 layers valid hexahedra with a closed outward boundary", "[mesh][phantom]") {
  for (const auto& [cells, layers] : {std::pair{4, 2}, std::pair{6, 3}, std::pair{10, 5}}) {
    for (const int seed : {1, 2, 3}) {
      INFO("cells " << cells << ", layers " << layers << ", seed " << seed);
      MeshPhantomParams p;
      p.cells = cells;
      p.layers = layers;
      p.seed = seed;
      const auto out = mesh_phantom_run({}, p, null_context());
      const Mesh& m = *out.mesh;
      CHECK(m.cell_count() == static_cast<std::size_t>(cells * cells * cells + 6 * cells * cells * layers));
      // inner cube nodes plus one layer of surface nodes per shell layer, shared between the faces
      const std::size_t surface_nodes = static_cast<std::size_t>(6 * cells * cells + 2);
      CHECK(m.points.size() == static_cast<std::size_t>((cells + 1) * (cells + 1) * (cells + 1)) + layers * surface_nodes);
      double worst = 1;
      for (const auto& q : mesh_quality(m)) worst = std::min(worst, q.scaled_jacobian);
      CHECK(worst > 0.3);
      const auto boundary = boundary_surface(m).surface;
      CHECK(boundary.points.size() == surface_nodes);
      CHECK(open_edges(boundary) == 0);
      CHECK(enclosed_volume(boundary) > 0);
    }
  }
}

TEST_CASE("the phantom's semi-axes, lobes and bend set its extent, and its seed its lobes", "[mesh][phantom]") {
  const auto extent = [](const MeshPhantomParams& p) {
    const auto m = mesh_phantom_run({}, p, null_context()).mesh;
    std::array<double, 3> lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
    for (const auto& x : m->points)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
    return std::pair{lo, hi};
  };
  MeshPhantomParams plain;
  plain.exponent = 2;
  plain.lobes = 0;
  plain.bend_deg = 0;
  plain.radii_mm = {30, 20, 10};
  const auto [lo, hi] = extent(plain);  // the ellipsoid: its surface nodes reach the axes' ends
  for (int a = 0; a < 3; ++a) {
    CHECK(hi[a] == Approx(plain.radii_mm[a]));
    CHECK(lo[a] == Approx(-plain.radii_mm[a]));
  }
  MeshPhantomParams box = plain;
  box.exponent = 4;  // a superellipsoid holds the sphere
  CHECK(extent(box).second[0] >= 30 - 1e-9);
  MeshPhantomParams bent = plain;
  bent.bend_deg = 90;  // the x axis onto a quarter circle of radius 2 x 30 / (pi / 2): the tip (30, 0, 0) rises
  const auto straight_mesh = mesh_phantom_run({}, plain, null_context()).mesh;
  const auto bent_mesh = mesh_phantom_run({}, bent, null_context()).mesh;
  std::size_t tip = 0;
  for (std::size_t i = 0; i < straight_mesh->points.size(); ++i)
    if (straight_mesh->points[i][0] > straight_mesh->points[tip][0]) tip = i;
  const double radius = 120 / M_PI;
  CHECK(bent_mesh->points[tip][0] == Approx(radius * std::sin(30 / radius)));
  CHECK(bent_mesh->points[tip][1] == Approx(radius * (1 - std::cos(30 / radius))));
  CHECK(bent_mesh->points[tip][2] == Approx(0).margin(1e-12));
  MeshPhantomParams a, b;
  b.seed = 2;
  CHECK(mesh_phantom_run({}, a, null_context()).mesh->points != mesh_phantom_run({}, b, null_context()).mesh->points);
  CHECK(mesh_phantom_run({}, a, null_context()).mesh->points == mesh_phantom_run({}, a, null_context()).mesh->points);
}

TEST_CASE("a bend around a centre inside the mesh is refused", "[mesh][phantom]") {
  MeshPhantomParams p;
  p.radii_mm = {20, 30, 10};
  p.bend_deg = 150;
  CHECK_THROWS_WITH(mesh_phantom_run({}, p, null_context()),
                    "bend_deg 150 bends the mesh around a centre inside it (15.28 mm from the axis; the mesh reaches 15.47 mm)");
}
