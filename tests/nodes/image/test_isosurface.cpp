// image.isosurface on generated balls: position, orientation, closure, components, border closing.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/image/isosurface.h"
#include "nodes/types/surface_measures.h"

using namespace mf;
using namespace mf::nodes::image;

namespace {

using P = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

// R - |x - c| at every voxel centre: its zero level is the sphere, and linear interpolation along a voxel
// edge finds it to O(h^2 / R).
std::shared_ptr<Image> ball(const Grid& grid, const std::vector<std::pair<P, double>>& balls) {
  auto image = std::make_shared<Image>(grid);
  for (std::int64_t k = 0; k < grid.dims[2]; ++k)
    for (std::int64_t j = 0; j < grid.dims[1]; ++j)
      for (std::int64_t i = 0; i < grid.dims[0]; ++i) {
        const P x = grid.to_world({double(i), double(j), double(k)});
        double v = -1e9;
        for (const auto& [c, r] : balls) v = std::max(v, r - std::hypot(x[0] - c[0], x[1] - c[1], x[2] - c[2]));
        image->data[grid.index(i, j, k)] = static_cast<float>(v);
      }
  return image;
}

Grid oblique_grid(bool mirrored) {
  Grid g;
  g.dims = {34, 30, 26};
  g.spacing = {0.9, 1.0, 1.2};
  g.origin = {-20, 5, 12};
  const double a = 0.4, c = std::cos(a), s = std::sin(a);
  g.direction = {c, -s, 0, s, c, 0, 0, 0, mirrored ? -1.0 : 1.0};
  return g;
}

P centre_of(const Grid& g) { return g.to_world({0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)}); }

double radius_error(const Surface& s, const P& c, double r) {
  double worst = 0;
  for (const auto& x : s.points) worst = std::max(worst, std::abs(std::hypot(x[0] - c[0], x[1] - c[1], x[2] - c[2]) - r));
  return worst;
}

}  // namespace

TEST_CASE("the isosurface of a ball on an oblique anisotropic grid lies on its sphere in world mm, closed and outward", "[image][isosurface]") {
  for (const bool mirrored : {false, true}) {
    const Grid g = oblique_grid(mirrored);
    const P c = centre_of(g);
    const double r = 10.0;
    const auto out = isosurface_run({ball(g, {{c, r}})}, {.threshold = 0.0}, null_context());
    INFO("mirrored direction " << mirrored);
    CHECK(radius_error(*out.surface, c, r) < 0.03);
    CHECK(out.stats->get("components").value() == 1);
    CHECK(out.stats->get("open_edges").value() == 0);
    CHECK(open_edges(*out.surface) == 0);
    // outward: the enclosed volume is positive and close to the ball's
    CHECK(out.stats->get("volume").value() == Approx(4.0 / 3.0 * kPi * r * r * r).epsilon(0.01));
    CHECK(out.stats->get("area").value() == Approx(4.0 * kPi * r * r).epsilon(0.01));
  }
}

TEST_CASE("the largest component is kept by default, every component on request", "[image][isosurface]") {
  Grid g;
  g.dims = {50, 24, 24};
  const P big{15, 11.5, 11.5}, small{38, 11.5, 11.5};
  const auto image = ball(g, {{big, 8.0}, {small, 4.0}});
  const auto largest = isosurface_run({image}, {.threshold = 0.0}, null_context());
  CHECK(largest.stats->get("components").value() == 2);
  CHECK(radius_error(*largest.surface, big, 8.0) < 0.05);
  const auto all = isosurface_run({image}, {.threshold = 0.0, .components = "all"}, null_context());
  CHECK(all.surface->triangles.size() > largest.surface->triangles.size());
  CHECK(all.stats->get("volume").value() == Approx(4.0 / 3.0 * kPi * (512.0 + 64.0)).epsilon(0.02));
  // the kept surface's points are exactly those its triangles use
  std::vector<char> used(largest.surface->points.size(), 0);
  for (const auto& t : largest.surface->triangles)
    for (const auto v : t) used[v] = 1;
  CHECK(std::count(used.begin(), used.end(), 1) == static_cast<long>(used.size()));
}

TEST_CASE("an object cut by the image border is closed there at the border voxel centres unless asked not to", "[image][isosurface]") {
  Grid g;
  g.dims = {20, 30, 30};
  const P c{2, 14.5, 14.5};  // the ball pokes out of the x = -0.5 face
  const auto image = ball(g, {{c, 10.0}});
  const auto closed = isosurface_run({image}, {.threshold = 0.0}, null_context());
  CHECK(closed.stats->get("open_edges").value() == 0);
  double min_x = 1e9;
  for (const auto& x : closed.surface->points) min_x = std::min(min_x, x[0]);
  CHECK(min_x == Approx(0.0).margin(1e-6));
  CHECK(closed.stats->get("volume").value() > 0);
  const auto open = isosurface_run({image}, {.threshold = 0.0, .close_at_border = false}, null_context());
  CHECK(open.stats->get("open_edges").value() > 0);
}

TEST_CASE("pre-smoothing keeps a mask's sphere within a voxel and smooths its staircase", "[image][isosurface]") {
  Grid g;
  g.dims = {32, 32, 32};
  const P c{15.5, 15.5, 15.5};
  auto mask = ball(g, {{c, 10.0}});
  for (auto& v : mask->data) v = v > 0 ? 1.0f : 0.0f;
  const auto raw = isosurface_run({mask}, {.threshold = 0.5}, null_context());
  const auto smooth = isosurface_run({mask}, {.threshold = 0.5, .sigma_mm = 1.0}, null_context());
  CHECK(radius_error(*raw.surface, c, 10.0) < 1.0);
  CHECK(radius_error(*smooth.surface, c, 10.0) < radius_error(*raw.surface, c, 10.0));
}

TEST_CASE("a threshold the image never crosses is an error naming its range", "[image][isosurface]") {
  Grid g;
  g.dims = {8, 8, 8};
  auto image = std::make_shared<Image>(g);
  for (auto& v : image->data) v = 3.0f;
  CHECK_THROWS_WITH(isosurface_run({image}, {.threshold = 5.0}, null_context()),
                    Catch::Contains("the image does not cross threshold 5 (its intensities are 3 .. 3)"));
}
