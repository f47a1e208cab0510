// mesh.voxelize: exact masks where rows run through vertices and edges, the ball round trip, grids.
#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

#include "nodes/image/isosurface.h"
#include "nodes/mesh/scanline.h"
#include "nodes/mesh/voxelize.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

Grid cube_grid(std::int64_t n) {
  Grid g;
  g.dims = {n, n, n};
  return g;
}

VoxelizeParams binary(std::string inside = "parity") {
  VoxelizeParams p;
  p.sigma_vox = 0;
  p.inside = std::move(inside);
  return p;
}

Surface reversed(Surface s) {
  for (auto& t : s.triangles) std::swap(t[1], t[2]);
  return s;
}

std::int64_t count_inside(const std::vector<float>& mask) {
  return std::count_if(mask.begin(), mask.end(), [](float v) { return v > 0.5f; });
}

}  // namespace

TEST_CASE("a box whose faces and edges lie on rows is filled exactly by the perturbation rule, either orientation", "[mesh][voxelize]") {
  // y and z faces on integer rows (rows run along them, through the corners and the diagonals); x faces
  // between voxel centres. The row (j, k) is read as (j + e, k + e^2): inside for j in [4, 11), k in [5, 15).
  const Grid g = cube_grid(20);
  const Surface b = box({3.25, 4, 5}, {12.25, 11, 15});
  for (const auto& s : {b, reversed(b)})
    for (const auto rule : {InsideRule::Parity, InsideRule::NonZero}) {
      const auto mask = inside_mask(s, g, rule);
      std::int64_t wrong = 0;
      for (std::int64_t k = 0; k < 20; ++k)
        for (std::int64_t j = 0; j < 20; ++j)
          for (std::int64_t i = 0; i < 20; ++i) {
            const bool inside = i >= 4 && i <= 12 && j >= 4 && j < 11 && k >= 5 && k < 15;
            wrong += (mask[g.index(i, j, k)] > 0) != inside;
          }
      CHECK(wrong == 0);
      CHECK(count_inside(mask) == 9 * 7 * 10);
    }
}

TEST_CASE("an octahedron with its vertices on rows is voxelised exactly as its analytic inside test", "[mesh][voxelize]") {
  Surface s;
  const P3 c{10.25, 10, 10};
  const double r = 6;
  s.points = {{c[0] + r, c[1], c[2]}, {c[0] - r, c[1], c[2]}, {c[0], c[1] + r, c[2]},
              {c[0], c[1] - r, c[2]}, {c[0], c[1], c[2] + r}, {c[0], c[1], c[2] - r}};
  s.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const Grid g = cube_grid(21);
  const auto mask = inside_mask(s, g, InsideRule::Parity);
  std::int64_t wrong = 0, inside_count = 0;
  for (std::int64_t k = 0; k < 21; ++k)
    for (std::int64_t j = 0; j < 21; ++j)
      for (std::int64_t i = 0; i < 21; ++i) {
        // |x - cx| has fractional part 0.25 or 0.75, so no centre lies on the surface
        const bool inside = std::abs(i - c[0]) + std::abs(j - c[1]) + std::abs(k - c[2]) < r;
        inside_count += inside;
        wrong += (mask[g.index(i, j, k)] > 0) != inside;
      }
  CHECK(inside_count > 200);
  CHECK(wrong == 0);
}

TEST_CASE("parity leaves the overlap of two boxes out, nonzero unions them", "[mesh][voxelize]") {
  Surface two = box({2.5, 2.5, 2.5}, {10.5, 10.5, 10.5});
  const Surface other = box({6.5, 6.5, 6.5}, {14.5, 14.5, 14.5});
  const auto base = static_cast<std::int64_t>(two.points.size());
  two.points.insert(two.points.end(), other.points.begin(), other.points.end());
  for (auto t : other.triangles) two.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const Grid g = cube_grid(18);
  CHECK(count_inside(inside_mask(two, g, InsideRule::Parity)) == 2 * 512 - 2 * 64);
  CHECK(count_inside(inside_mask(two, g, InsideRule::NonZero)) == 2 * 512 - 64);
}

TEST_CASE("voxelising a ball and taking its isosurface at 0.5 gives the sphere back within half a voxel", "[mesh][voxelize]") {
  const P3 c{1.3, -2.1, 0.7};
  const double r = 10;
  const auto sphere = std::make_shared<Surface>(icosphere(c, r, 5));
  for (const double spacing : {1.0, 0.7}) {
    VoxelizeParams p;
    p.spacing_mm = spacing;
    const auto out = voxelize_run({sphere, nullptr, nullptr}, p, null_context());
    const auto iso = nodes::image::isosurface_run({out.image}, {.threshold = 0.5}, null_context());
    double worst = 0;
    for (const auto& x : iso.surface->points) worst = std::max(worst, std::abs(dist(x, c) - r));
    INFO("spacing " << spacing << " mm: largest radial error " << worst << " mm");
    // at 1 mm the grid, centred on the ball, has a voxel centre exactly on the ball's lowest point: the
    // worst case, half a voxel, is reached there
    CHECK(worst <= 0.5 * spacing + 1e-9);
    CHECK(out.stats->get("volume").value() == Approx(out.stats->get("surface_volume").value()).epsilon(0.03));
    // the anti-aliasing kernel is normalised: the blurred mass is the voxel count
    const double mass = std::accumulate(out.image->data.begin(), out.image->data.end(), 0.0);
    CHECK(mass == Approx(out.stats->get("voxels_inside").value()).epsilon(1e-5));
  }
}

TEST_CASE("on an oblique reference grid the ball is voxelised in world mm", "[mesh][voxelize]") {
  const P3 c{5, 6, 7};
  const double r = 8;
  Grid g;
  g.dims = {30, 34, 28};
  g.spacing = {0.8, 0.7, 0.9};
  const double a = 0.5, co = std::cos(a), si = std::sin(a);
  g.direction = {co, 0, si, 0, -1, 0, si, 0, -co};  // a rotation and a mirror
  g.origin = {0, 0, 0};
  const auto centre = g.to_world({14.5, 16.5, 13.5});
  g.origin = {c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]};
  auto reference = std::make_shared<Image>(g);
  const auto out = voxelize_run({std::make_shared<Surface>(icosphere(c, r, 5)), nullptr, reference}, binary(), null_context());
  REQUIRE(out.image->grid.same_geometry(g));
  std::int64_t wrong = 0;
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i) {
        const double d = dist(g.to_world({double(i), double(j), double(k)}), c);
        if (std::abs(d - r) < 0.05) continue;  // within the icosphere's chord sag
        wrong += (out.image->at(i, j, k) > 0) != (d < r);
      }
  CHECK(wrong == 0);
}

TEST_CASE("the boundary of a hex block voxelises to the same mask as its box", "[mesh][voxelize]") {
  const auto block = hex_block({4, 5, 3}, 2.5, {0.31, 0.17, 0.53});
  const auto b = std::make_shared<Surface>(box({0.31, 0.17, 0.53}, {10.31, 12.67, 8.03}));
  const auto from_mesh = voxelize_run({nullptr, block, nullptr}, binary(), null_context());
  const auto from_box = voxelize_run({b, nullptr, nullptr}, binary(), null_context());
  REQUIRE(from_mesh.image->grid.same_geometry(from_box.image->grid));
  CHECK(from_mesh.image->data == from_box.image->data);
  CHECK(from_mesh.stats->get("surface_volume").value() == Approx(10.0 * 12.5 * 7.5));
  CHECK(from_mesh.stats->get("open_edges").value() == 0);
  CHECK(count_inside(from_mesh.image->data) > 0);
}

TEST_CASE("voxelize wants exactly one of a surface and a mesh", "[mesh][voxelize]") {
  const auto b = std::make_shared<Surface>(box({0, 0, 0}, {1, 1, 1}));
  CHECK_THROWS_WITH(voxelize_run({nullptr, nullptr, nullptr}, {}, null_context()),
                    "neither a surface nor a mesh is connected");
  CHECK_THROWS_WITH(voxelize_run({b, hex_block({1, 1, 1}, 1.0), nullptr}, {}, null_context()),
                    "both a surface and a mesh are connected");
}

TEST_CASE("a bounding grid is centred on the points and reaches the margin on every side", "[mesh][voxelize]") {
  const Grid g = bounding_grid({{0, 0, 0}, {10, 4, 1}}, 1.5, 2.0);
  CHECK(g.dims == std::array<std::int64_t, 3>{11, 7, 5});
  for (int a = 0; a < 3; ++a) {
    const double first = g.origin[a], last = g.origin[a] + g.spacing[a] * (g.dims[a] - 1);
    CHECK(first <= -2.0);
    CHECK(last >= (a == 0 ? 12.0 : a == 1 ? 6.0 : 3.0));
    CHECK(first + last == Approx(a == 0 ? 10.0 : a == 1 ? 4.0 : 1.0));
  }
}
