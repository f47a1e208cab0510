// nodes/image/gaussian.cpp: the separable Gaussian kernel shared by smoothing, regularisation and pyramids.
#include "nodes/image/gaussian.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <random>

namespace mf {
namespace {

Image image_of(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing = {1, 1, 1}, float value = 0) {
  Grid g;
  g.dims = dims;
  g.spacing = spacing;
  Image img(g);
  std::fill(img.data.begin(), img.data.end(), value);
  return img;
}

Image impulse(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing = {1, 1, 1}) {
  Image img = image_of(dims, spacing);
  img.data[img.grid.index(dims[0] / 2, dims[1] / 2, dims[2] / 2)] = 1;
  return img;
}

double sum_of(const Image& img) { return std::accumulate(img.data.begin(), img.data.end(), 0.0); }

// Second moment of an impulse response along `axis`, in mm^2 (the response's variance).
double second_moment_mm2(const Image& r, int axis) {
  const auto& d = r.grid.dims;
  double m = 0, total = 0;
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      for (std::int64_t i = 0; i < d[0]; ++i) {
        const std::int64_t idx[3] = {i, j, k};
        const double x = (idx[axis] - d[axis] / 2) * r.grid.spacing[axis];
        const double w = r.at(i, j, k);
        m += w * x * x;
        total += w;
      }
  return m / total;
}

// Sample variance of the voxels at least `border` voxels from every (smoothed) face.
double interior_variance(const Image& img, int border) {
  const auto& d = img.grid.dims;
  double s = 0, s2 = 0;
  std::int64_t n = 0;
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = border; j < d[1] - border; ++j)
      for (std::int64_t i = border; i < d[0] - border; ++i) {
        if (d[2] > 1 && (k < border || k >= d[2] - border)) continue;
        const double v = img.at(i, j, k);
        s += v;
        s2 += v * v;
        ++n;
      }
  const double mean = s / n;
  return s2 / n - mean * mean;
}

Image white_noise(std::array<std::int64_t, 3> dims, unsigned seed) {
  Image img = image_of(dims);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (auto& v : img.data) v = n(rng);
  return img;
}

}  // namespace

TEST_CASE("a constant image stays constant", "[gaussian]") {
  const Image img = image_of({20, 17, 9}, {1, 1.5, 2}, 42.5f);
  const Image out = gaussian_blur(img, 3.0);
  for (float v : out.data) REQUIRE(v == Approx(42.5).epsilon(1e-5));
  CHECK(out.grid.same_geometry(img.grid));
}

TEST_CASE("sigma 0 is the identity", "[gaussian]") {
  const Image noise = white_noise({12, 10, 8}, 3);
  CHECK(gaussian_blur(noise, 0.0).data == noise.data);
  CHECK(gaussian_blur(noise, -1.0).data == noise.data);
}

TEST_CASE("the total of an image away from the borders is preserved", "[gaussian]") {
  Image img = image_of({40, 40, 40});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 100);
  for (std::int64_t k = 15; k < 25; ++k)
    for (std::int64_t j = 15; j < 25; ++j)
      for (std::int64_t i = 15; i < 25; ++i) img.data[img.grid.index(i, j, k)] = u(rng);
  const Image out = gaussian_blur(img, 2.0);  // radius 6: nothing reaches the border
  CHECK(sum_of(out) == Approx(sum_of(img)).epsilon(1e-5));
}

TEST_CASE("the impulse response is a normalised Gaussian of the requested width", "[gaussian]") {
  const double sigma = 2.0;
  const Image r = gaussian_blur(impulse({31, 31, 31}), sigma);
  CHECK(sum_of(r) == Approx(1.0).epsilon(1e-5));
  for (int axis = 0; axis < 3; ++axis) {
    INFO("axis " << axis);
    // Truncation at 3 sigma removes about 2.7% of the continuous variance.
    const double m = second_moment_mm2(r, axis);
    CHECK(m > 0.96 * sigma * sigma);
    CHECK(m < 1.0 * sigma * sigma);
  }
  // Separable and symmetric: r(i, j, k) = g(i) g(j) g(k).
  const std::int64_t c = 15;
  const double g0 = std::cbrt(r.at(c, c, c));
  const double g1 = r.at(c + 1, c, c) / (g0 * g0);
  CHECK(r.at(c, c - 1, c) == Approx(g1 * g0 * g0).epsilon(1e-5));
  CHECK(r.at(c + 1, c + 1, c + 1) == Approx(g1 * g1 * g1).epsilon(1e-4));
  CHECK(g1 / g0 == Approx(std::exp(-0.5 / (sigma * sigma))).epsilon(1e-5));
}

TEST_CASE("sigma is in millimetres: anisotropic voxels are smoothed isotropically", "[gaussian]") {
  const double sigma = 2.0;
  const Image r = gaussian_blur(impulse({41, 21, 81}, {1.0, 2.0, 0.5}), sigma);
  CHECK(sum_of(r) == Approx(1.0).epsilon(1e-5));
  for (int axis = 0; axis < 3; ++axis) {
    INFO("axis " << axis);
    const double m = second_moment_mm2(r, axis);
    CHECK(m > 0.96 * sigma * sigma);
    CHECK(m < 1.01 * sigma * sigma);
  }
}

TEST_CASE("per-axis sigmas smooth only the axes asked for", "[gaussian]") {
  const Image r = gaussian_blur(impulse({21, 21, 21}), std::array<double, 3>{0.0, 2.0, 0.0});
  for (std::int64_t k = 0; k < 21; ++k)
    for (std::int64_t j = 0; j < 21; ++j)
      for (std::int64_t i = 0; i < 21; ++i)
        if (i != 10 || k != 10) REQUIRE(r.at(i, j, k) == 0.0f);
  CHECK(second_moment_mm2(r, 1) == Approx(4.0).epsilon(0.04));
}

TEST_CASE("white noise variance drops by the theoretical factor", "[gaussian]") {
  // Var(g * n) = sd^2 * prod over axes of sum_i g_i^2, and sum_i g_i^2 -> 1 / (2 sqrt(pi) sigma).
  for (double sigma : {1.0, 1.5}) {
    INFO("sigma " << sigma);
    const Image noise = white_noise({80, 80, 80}, 17);
    const Image out = gaussian_blur(noise, sigma);
    const int border = static_cast<int>(std::ceil(3 * sigma));
    const double theory = std::pow(1.0 / (2.0 * std::sqrt(M_PI) * sigma), 3);
    const double ratio = interior_variance(out, border) / interior_variance(noise, border);
    CHECK(ratio == Approx(theory).epsilon(0.05));
  }
}

TEST_CASE("a 2D image is smoothed in its plane only", "[gaussian]") {
  const double sigma = 1.5;
  const Image r = gaussian_blur(impulse({25, 25, 1}), sigma);
  CHECK(r.grid.dims[2] == 1);
  CHECK(sum_of(r) == Approx(1.0).epsilon(1e-5));
  CHECK(second_moment_mm2(r, 0) == Approx(sigma * sigma).epsilon(0.04));
  CHECK(second_moment_mm2(r, 1) == Approx(sigma * sigma).epsilon(0.04));
  const Image flat = gaussian_blur(image_of({9, 7, 1}, {1, 1, 1}, 3.0f), 2.0);
  for (float v : flat.data) REQUIRE(v == Approx(3.0).epsilon(1e-5));
  const Image noise = white_noise({512, 512, 1}, 23);
  const double theory = std::pow(1.0 / (2.0 * std::sqrt(M_PI) * sigma), 2);
  CHECK(interior_variance(gaussian_blur(noise, sigma), 5) / interior_variance(noise, 5) == Approx(theory).epsilon(0.05));
}

TEST_CASE("borders are replicated, not zero-padded", "[gaussian]") {
  // A ramp stays a ramp in the interior and bends only towards its flat (replicated) ends.
  Image ramp = image_of({30, 1, 1});
  for (std::int64_t i = 0; i < 30; ++i) ramp.data[i] = static_cast<float>(i);
  const Image out = gaussian_blur(ramp, 1.0);
  for (std::int64_t i = 3; i < 27; ++i) CHECK(out.data[i] == Approx(i).margin(1e-4));
  CHECK(out.data[0] > 0.0f);          // zero padding would pull it below 0
  CHECK(out.data[0] < 1.0f);
  CHECK(out.data[29] < 29.0f);
  CHECK(out.data[29] > 28.0f);
}

TEST_CASE("the result does not depend on how the lines are split over threads", "[gaussian]") {
  const Image noise = white_noise({33, 29, 31}, 9);
  CHECK(gaussian_blur(noise, 1.7).data == gaussian_blur(noise, 1.7).data);
}

}  // namespace mf
