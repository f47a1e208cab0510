// nodes/image/phantom.cpp: determinism per seed, geometry, the deformation convention, seeded noise.
#include "nodes/image/phantom.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

namespace mf::nodes::image {
namespace {

PhantomOut make(std::vector<int> dims, int seed, double deform_mm = 0, double noise_sd = 0, double spacing = 2.0) {
  PhantomParams p;
  p.dims = std::move(dims);
  p.seed = seed;
  p.deform_mm = deform_mm;
  p.noise_sd = noise_sd;
  p.spacing_mm = spacing;
  return phantom_run({}, p, null_context());
}

// Trilinear interpolation of `img` at a world point (border voxels replicated).
double sample(const Image& img, const std::array<double, 3>& world) {
  const auto ijk = img.grid.to_index(world);
  std::int64_t base[3];
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::clamp(ijk[a], 0.0, static_cast<double>(img.grid.dims[a] - 1));
    base[a] = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(x)), img.grid.dims[a] - 2);
    frac[a] = x - base[a];
  }
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    double w = 1;
    std::int64_t idx[3];
    for (int a = 0; a < 3; ++a) {
      const int bit = (c >> a) & 1;
      idx[a] = base[a] + bit;
      w *= bit ? frac[a] : 1 - frac[a];
    }
    v += w * img.at(idx[0], idx[1], idx[2]);
  }
  return v;
}

// The 8 voxel values around a world point: their minimum and maximum.
std::pair<double, double> corner_range(const Image& img, const std::array<double, 3>& world) {
  const auto ijk = img.grid.to_index(world);
  std::int64_t base[3];
  for (int a = 0; a < 3; ++a)
    base[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(ijk[a])), 0, img.grid.dims[a] - 2);
  double lo = 1e300, hi = -1e300;
  for (int c = 0; c < 8; ++c) {
    const double v = img.at(base[0] + (c & 1), base[1] + ((c >> 1) & 1), base[2] + ((c >> 2) & 1));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

struct WarpCheck {
  double mean_error = 0;       ///< mean |deformed(x) - trilinear undeformed(x + s u)|
  double flat_max_error = 0;   ///< the largest such error where the 8 corners differ by less than 1
  double outside = 0;          ///< fraction of voxels whose value is not within the corners' range +- 0.5
};

// Compares the deformed phantom with the undeformed one sampled at x + s u(x), at voxels at least
// `border` voxels inside. Trilinear sampling cannot follow the phantom's sub-voxel edges, so the
// meaningful bound is local: the value must lie within the range of the 8 surrounding voxels.
WarpCheck warp_check(const Image& deformed, const Image& undeformed, const Field& u, double s, int border) {
  WarpCheck out;
  std::int64_t n = 0, outside = 0;
  const auto& g = deformed.grid;
  for (std::int64_t k = border; k < g.dims[2] - border; ++k)
    for (std::int64_t j = border; j < g.dims[1] - border; ++j)
      for (std::int64_t i = border; i < g.dims[0] - border; ++i) {
        const auto v = g.index(i, j, k);
        auto x = g.to_world({double(i), double(j), double(k)});
        for (int a = 0; a < 3; ++a) x[a] += s * u.data[3 * v + a];
        const double value = deformed.data[v];
        const double e = std::abs(value - sample(undeformed, x));
        const auto [lo, hi] = corner_range(undeformed, x);
        out.mean_error += e;
        if (hi - lo < 1) out.flat_max_error = std::max(out.flat_max_error, e);
        if (value < lo - 0.5 || value > hi + 0.5) ++outside;
        ++n;
      }
  out.mean_error /= n;
  out.outside = static_cast<double>(outside) / n;
  return out;
}

}  // namespace

TEST_CASE("the same seed gives the same phantom and another seed another one", "[phantom]") {
  const auto a = make({16, 14, 12}, 7), b = make({16, 14, 12}, 7), c = make({16, 14, 12}, 8);
  CHECK(a.image->data == b.image->data);
  CHECK(a.image->digest() == b.image->digest());
  CHECK_FALSE(a.image->digest() == c.image->digest());
  const auto d1 = make({16, 14, 12}, 7, 3.0), d2 = make({16, 14, 12}, 7, 3.0);
  CHECK(d1.image->data == d2.image->data);
  CHECK(d1.displacement->data == d2.displacement->data);
}

TEST_CASE("the phantom is centred on the world origin with the requested grid", "[phantom]") {
  const auto p = make({10, 8, 6}, 1, 0, 0, 1.5);
  const Grid& g = p.image->grid;
  CHECK(g.dims == std::array<std::int64_t, 3>{10, 8, 6});
  CHECK(g.spacing == std::array<double, 3>{1.5, 1.5, 1.5});
  CHECK(g.origin == std::array<double, 3>{-6.75, -5.25, -3.75});
  const auto centre = g.to_world({4.5, 3.5, 2.5});
  for (double c : centre) CHECK(c == Approx(0).margin(1e-12));
  CHECK(p.displacement->grid.same_geometry(g));
}

TEST_CASE("without deformation the displacement is zero", "[phantom]") {
  const auto p = make({12, 12, 12}, 3);
  CHECK(std::all_of(p.displacement->data.begin(), p.displacement->data.end(), [](float v) { return v == 0.0f; }));
}

TEST_CASE("a line through the centre crosses background, skin, shell and interior", "[phantom]") {
  // dims 128 x 1 x 1: the x axis of the phantom (normalised x = w / 127 mm). The blobs sit within 0.5 of
  // the centre with radius <= 0.1 and amplitude <= 25, which bounds their effect at each sample.
  const auto p = make({128, 1, 1}, 1);
  auto at = [&](double q) { return p.image->at(static_cast<std::int64_t>(std::lround((q * 127 + 127) / 2)), 0, 0); };
  CHECK(at(0.95) == Approx(0).margin(0.01));  // outside the skin (0.80)
  CHECK(at(-0.95) == Approx(0).margin(0.01));
  CHECK(at(0.75) == Approx(60).margin(2));    // skin only
  CHECK(at(-0.75) == Approx(60).margin(2));
  CHECK(at(0.66) == Approx(150).margin(8));   // skin + shell (0.70), outside the interior (0.62)
  CHECK(at(-0.66) == Approx(150).margin(8));
}

TEST_CASE("the deformed phantom equals the undeformed one sampled at x + u", "[phantom]") {
  const std::vector<int> dims{40, 40, 40};
  const auto fixed = make(dims, 3);
  const auto moved = make(dims, 3, 4.0);
  const Field& u = *moved.displacement;
  double max_u = 0;
  for (std::size_t v = 0; v < u.data.size(); v += 3)
    max_u = std::max(max_u, std::sqrt(double(u.data[v]) * u.data[v] + u.data[v + 1] * u.data[v + 1] + u.data[v + 2] * u.data[v + 2]));
  CHECK(max_u > 2.0);   // the field moves voxels by about a voxel or more (spacing 2 mm)
  CHECK(max_u < 16.0);  // four bumps of at most 4 mm each
  const int border = 3;
  const auto plus = warp_check(*moved.image, *fixed.image, u, +1, border);
  const auto none = warp_check(*moved.image, *fixed.image, u, 0, border);
  const auto minus = warp_check(*moved.image, *fixed.image, u, -1, border);
  INFO("x+u: mean " << plus.mean_error << ", flat max " << plus.flat_max_error << ", outside " << plus.outside);
  INFO("x  : mean " << none.mean_error << ", flat max " << none.flat_max_error << ", outside " << none.outside);
  INFO("x-u: mean " << minus.mean_error << ", flat max " << minus.flat_max_error << ", outside " << minus.outside);
  // Where the undeformed phantom is flat around x + u, the deformed value matches it closely...
  CHECK(plus.flat_max_error < 1.0);
  // ...and almost everywhere it lies within the range of the 8 voxels around x + u.
  CHECK(plus.outside < 0.01);
  CHECK(plus.mean_error < 0.3 * none.mean_error);
  // The check discriminates: no warp, or the opposite convention x - u, fail it by far.
  CHECK(none.flat_max_error > 10);
  CHECK(none.outside > 0.1);
  CHECK(minus.outside > 0.1);
  CHECK(minus.mean_error > none.mean_error);
}

TEST_CASE("noise is seeded and has the requested standard deviation", "[phantom]") {
  const auto clean = make({32, 32, 32}, 4);
  const auto noisy = make({32, 32, 32}, 4, 0, 5.0);
  const auto again = make({32, 32, 32}, 4, 0, 5.0);
  CHECK(noisy.image->data == again.image->data);
  double s = 0, s2 = 0;
  const auto n = static_cast<double>(clean.image->data.size());
  for (std::size_t v = 0; v < clean.image->data.size(); ++v) {
    const double d = noisy.image->data[v] - clean.image->data[v];
    s += d;
    s2 += d * d;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  // 32768 samples: the sample sd is within 1.5% (about 4 standard errors) and the mean within 4 se.
  CHECK(sd == Approx(5.0).epsilon(0.015));
  CHECK(std::abs(mean) < 4 * 5.0 / std::sqrt(n));
}

TEST_CASE("dims of the wrong length are an error", "[phantom]") {
  try {
    make({16, 16}, 1);
    FAIL("made a phantom from two dims");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "dims has 2 values");
    CHECK(e.help() == "give three sizes, e.g. [64, 64, 64]");
  }
}

TEST_CASE("the phantom node declares its ports and defaults", "[phantom]") {
  const NodeType t = phantom_node();
  CHECK(t.id == "image.phantom");
  REQUIRE(t.outputs.size() == 2);
  CHECK(t.outputs[0].type == "image");
  CHECK(t.outputs[1].type == "field");
  CHECK(t.inputs.empty());
  REQUIRE(t.check);
  CHECK(t.check({std::vector<std::int64_t>{4, 4}, 2.0, 0.0, std::int64_t{1}, 0.0}, {}).first == "dims must have three values");
  CHECK(t.check({std::vector<std::int64_t>{4, 4, 4}, 2.0, 0.0, std::int64_t{1}, 0.0}, {}).first.empty());
}

}  // namespace mf::nodes::image
