#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/image/interpolate.h"
#include "nodes/image/resample.h"
#include "nodes/image/warp.h"

using namespace mf;

namespace {

Image random_image(std::array<std::int64_t, 3> dims, unsigned seed) {
  Grid g;
  g.dims = dims;
  g.spacing = {1.0, 1.5, 2.0};
  g.origin = {-3, 4, 10};
  Image img(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 100);
  for (auto& v : img.data) v = u(rng);
  return img;
}

Image smooth_image(std::array<std::int64_t, 3> dims, double spacing) {
  Grid g;
  g.dims = dims;
  g.spacing = {spacing, spacing, spacing};
  Image img(g);
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const auto x = g.to_world({double(i), double(j), double(k)});
        img.data[g.index(i, j, k)] = static_cast<float>(std::sin(x[0] / 4) * std::cos(x[1] / 5) + x[2] / 10);
      }
  return img;
}

}  // namespace

TEST_CASE("linear and cubic interpolation return the samples at voxel centres") {
  const Image img = random_image({9, 8, 7}, 1);
  for (auto mode : {Interpolation::Linear, Interpolation::Cubic}) {
    const ImageSampler s(img, mode);
    for (std::int64_t k = 0; k < 7; ++k)
      for (std::int64_t j = 0; j < 8; ++j)
        for (std::int64_t i = 0; i < 9; ++i)
          CHECK(s.at_index({double(i), double(j), double(k)}, -1) == Approx(img.at(i, j, k)).margin(2e-3));
  }
}

TEST_CASE("cubic interpolation of a smooth image between voxels is closer to the truth than linear") {
  const Image img = smooth_image({24, 24, 24}, 1.0);
  const ImageSampler lin(img, Interpolation::Linear), cub(img, Interpolation::Cubic);
  double err_lin = 0, err_cub = 0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(4, 19);
  for (int n = 0; n < 500; ++n) {
    const std::array<double, 3> x{u(rng), u(rng), u(rng)};
    const double truth = std::sin(x[0] / 4) * std::cos(x[1] / 5) + x[2] / 10;
    err_lin += std::abs(lin.at_world(x, 0) - truth);
    err_cub += std::abs(cub.at_world(x, 0) - truth);
  }
  CHECK(err_cub < 0.2 * err_lin);
}

TEST_CASE("points beyond half a voxel outside the grid get the outside value") {
  const Image img = random_image({4, 4, 4}, 2);
  const ImageSampler s(img, Interpolation::Linear);
  CHECK(s.at_index({-0.4, 0, 0}, -7) == Approx(img.at(0, 0, 0)));
  CHECK(s.at_index({-0.6, 0, 0}, -7) == -7);
  CHECK(s.at_index({0, 3.6, 0}, -7) == -7);
  CHECK(s.at_index({std::nan(""), 0, 0}, -7) == -7);
}

TEST_CASE("image.warp through a one-voxel translation shifts the image by one voxel") {
  const Image img = random_image({6, 5, 4}, 4);
  auto in = nodes::image::WarpIn{std::make_shared<Image>(img),
                                 Transform::affine({1, 0, 0, 1.0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}), nullptr};
  for (const char* mode : {"linear", "cubic"}) {
    nodes::image::WarpParams p;
    p.interpolation = mode;
    p.outside_value = -1;
    const auto out = nodes::image::warp_run(in, p, null_context()).warped;
    for (std::int64_t k = 0; k < 4; ++k)
      for (std::int64_t j = 0; j < 5; ++j) {
        for (std::int64_t i = 0; i < 5; ++i) CHECK(out->at(i, j, k) == Approx(img.at(i + 1, j, k)).margin(2e-3));
        CHECK(out->at(5, j, k) == -1);  // maps a whole voxel beyond the grid
      }
  }
}

TEST_CASE("warping through a dense field on the target grid, one affine, or resampling: the direct paths agree with the general chain") {
  Image moving = random_image({12, 10, 8}, 3);
  Image target = random_image({9, 7, 6}, 4);
  target.grid.origin = {-1, 5, 11};
  // Oblique grids, each its own rotation: the direct path's per-row index map must hold for any direction.
  const double c = std::cos(0.3), s = std::sin(0.3), c2 = std::cos(-0.2), s2 = std::sin(-0.2);
  moving.grid.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  target.grid.direction = {1, 0, 0, 0, c2, -s2, 0, s2, c2};
  auto field = std::make_shared<Field>(target.grid);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-2, 2);
  for (auto& v : field->data) v = u(rng);
  const auto dense = Transform().prepend(TransformElement::displacement(field));
  // The same field followed by an identity affine: no longer a lone field, so the general path.
  const auto chained = dense->append(TransformElement::affine({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
  for (auto mode : {Interpolation::Linear, Interpolation::Cubic}) {
    const Image fast = warp_image(moving, target.grid, *dense, mode, -1.0f);
    const Image general = warp_image(moving, target.grid, *chained, mode, -1.0f);
    for (std::size_t v = 0; v < fast.data.size(); ++v) CHECK(fast.data[v] == Approx(general.data[v]).margin(1e-3));
    // A zero B-spline element in front: the same map, through the general path.
    const auto zero = TransformElement::ffd(std::make_shared<BSplineField>(target.grid));
    const auto rotated = Transform::affine({c2, 0, s2, 1.5, 0, 1, 0, -0.7, -s2, 0, c2, 0.4, 0, 0, 0, 1});
    for (const auto& t : {std::make_shared<Transform>(), rotated}) {
      const Image direct = warp_image(moving, target.grid, *t, mode, -1.0f);
      const Image general = warp_image(moving, target.grid, *t->prepend(zero), mode, -1.0f);
      int inside = 0;
      for (std::size_t v = 0; v < direct.data.size(); ++v) {
        CHECK(direct.data[v] == Approx(general.data[v]).margin(1e-3));
        inside += direct.data[v] != -1.0f;
      }
      CHECK(inside > 50);  // the grids overlap: both paths sample the moving image, not only its outside
    }
  }
}

TEST_CASE("image.resample keeps world positions: a linear ramp is sampled exactly on a coarser grid") {
  Grid g;
  g.dims = {21, 11, 1};
  g.spacing = {1, 1, 1};
  g.origin = {5, -5, 0};
  auto img = std::make_shared<Image>(g);
  for (std::int64_t j = 0; j < 11; ++j)
    for (std::int64_t i = 0; i < 21; ++i) {
      const auto x = g.to_world({double(i), double(j), 0});
      img->data[g.index(i, j, 0)] = static_cast<float>(2 * x[0] - 3 * x[1]);
    }
  nodes::image::ResampleParams p;
  p.spacing_mm = {2.5};
  p.antialias = false;
  const auto out = nodes::image::resample_run({img, nullptr}, p, null_context()).resampled;
  CHECK(out->grid.dims == std::array<std::int64_t, 3>{9, 5, 1});
  CHECK(out->grid.origin == g.origin);
  for (std::int64_t j = 0; j < 5; ++j)
    for (std::int64_t i = 0; i < 9; ++i) {
      const auto x = out->grid.to_world({double(i), double(j), 0});
      CHECK(out->at(i, j, 0) == Approx(2 * x[0] - 3 * x[1]).margin(1e-3));
    }
}

TEST_CASE("image.resample onto its own grid is the identity, and wants exactly one of reference and spacing") {
  const auto img = std::make_shared<Image>(random_image({5, 6, 7}, 5));
  nodes::image::ResampleParams p;
  const auto same = nodes::image::resample_run({img, img}, p, null_context()).resampled;
  for (std::size_t v = 0; v < img->data.size(); ++v) CHECK(same->data[v] == Approx(img->data[v]).margin(1e-4));
  CHECK_THROWS_WITH(nodes::image::resample_run({img, nullptr}, p, null_context()),
                    "image.resample needs a reference image or spacing_mm");
  p.spacing_mm = {2};
  CHECK_THROWS_WITH(nodes::image::resample_run({img, img}, p, null_context()),
                    "image.resample got both a reference image and spacing_mm");
}

TEST_CASE("image.resample smooths before coarsening, so a checkerboard does not alias") {
  Grid g;
  g.dims = {64, 64, 1};
  auto img = std::make_shared<Image>(g);
  for (std::int64_t j = 0; j < 64; ++j)
    for (std::int64_t i = 0; i < 64; ++i) img->data[g.index(i, j, 0)] = ((i + j) % 2) ? 100.f : 0.f;
  nodes::image::ResampleParams p;
  p.spacing_mm = {4};
  auto worst = [](const Image& im) {  // largest distance from the true local mean, 50
    float d = 0;
    for (std::int64_t j = 2; j < im.grid.dims[1] - 2; ++j)
      for (std::int64_t i = 2; i < im.grid.dims[0] - 2; ++i) d = std::max(d, std::abs(im.at(i, j, 0) - 50.f));
    return d;
  };
  const auto smooth = nodes::image::resample_run({img, nullptr}, p, null_context()).resampled;
  p.antialias = false;
  const auto aliased = nodes::image::resample_run({img, nullptr}, p, null_context()).resampled;
  CHECK(worst(*aliased) == 50);  // every 4th sample of a checkerboard is one colour
  CHECK(worst(*smooth) < 5);
}
