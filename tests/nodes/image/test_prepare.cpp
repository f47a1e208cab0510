#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/image/crop.h"
#include "nodes/image/match_intensity.h"
#include "nodes/image/pad_common.h"
#include "nodes/image/threshold.h"

using namespace mf;
using namespace mf::nodes::image;

namespace {

// A bright ball (value 100 + noise) on a dark background (value 5 + noise), ball radius 6 voxels.
std::shared_ptr<Image> ball_image(double scale, double offset, unsigned seed) {
  Grid g;
  g.dims = {24, 24, 24};
  g.spacing = {1.5, 1.5, 1.5};
  g.origin = {-17, -20, 3};
  auto img = std::make_shared<Image>(g);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 3);
  for (std::int64_t k = 0; k < 24; ++k)
    for (std::int64_t j = 0; j < 24; ++j)
      for (std::int64_t i = 0; i < 24; ++i) {
        const double r2 = (i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) + (k - 11.5) * (k - 11.5);
        // Inside: a radial gradient, so percentiles differ.
        const double v = r2 < 36 ? 60 + 40 * (1 - std::sqrt(r2) / 6) : 5;
        img->data[g.index(i, j, k)] = static_cast<float>(scale * (v + noise(rng)) + offset);
      }
  return img;
}

}  // namespace

TEST_CASE("image.threshold keeps the voxels inside the window") {
  const auto img = ball_image(1, 0, 1);
  ThresholdParams p;
  p.lower = 40;
  const auto mask = threshold_run({img}, p, null_context()).mask;
  std::size_t inside = 0;
  for (float v : mask->data) inside += v == 1.0f;
  CHECK(inside > 700);  // 4/3 pi 6^3 = 905 voxels
  CHECK(inside < 1100);
}

TEST_CASE("image.crop to a mask's bounding box plus a margin keeps world positions") {
  const auto img = ball_image(1, 0, 2);
  ThresholdParams tp;
  tp.lower = 40;
  const auto mask = threshold_run({img}, tp, null_context()).mask;
  CropParams p;
  p.margin_mm = 1.5;
  const auto out = crop_run({img, mask}, p, null_context()).cropped;
  for (int a = 0; a < 3; ++a) CHECK(out->grid.dims[a] >= 13);
  for (int a = 0; a < 3; ++a) CHECK(out->grid.dims[a] <= 15);
  const auto w = out->grid.to_world({2, 3, 4});
  const auto ijk = img->grid.to_index(w);
  CHECK(out->at(2, 3, 4) == img->at(std::llround(ijk[0]), std::llround(ijk[1]), std::llround(ijk[2])));
}

TEST_CASE("image.crop refuses a box outside the image and an empty mask") {
  const auto img = ball_image(1, 0, 3);
  CropParams p;
  p.box_min_mm = {500, 500, 500};
  p.box_max_mm = {600, 600, 600};
  CHECK_THROWS_WITH(crop_run({img, nullptr}, p, null_context()),
                    Catch::StartsWith("the crop box misses the image (24x24x24 @ 1.5x1.5x1.5 mm)"));
  const auto empty = std::make_shared<Image>(img->grid);
  CHECK_THROWS_WITH(crop_run({img, empty}, {}, null_context()), "the crop mask is empty");
}

TEST_CASE("image.pad_common puts both images on one grid holding both, a copied exactly") {
  const auto a = ball_image(1, 0, 4);
  Grid bg = a->grid;
  bg.dims = {10, 30, 12};
  bg.spacing = {2, 1, 3};
  bg.origin = {10, -30, -10};
  auto b = std::make_shared<Image>(bg);
  std::fill(b->data.begin(), b->data.end(), 7.0f);
  const auto out = pad_common_run({a, b}, {}, null_context());
  const Grid& g = out.a->grid;
  CHECK(out.b->grid.same_geometry(g));
  // Every corner of both images is inside the common grid.
  for (const Grid* src : {&a->grid, &bg})
    for (int c = 0; c < 8; ++c) {
      const auto ijk = g.to_index(src->to_world({(c & 1) ? double(src->dims[0] - 1) : 0, (c & 2) ? double(src->dims[1] - 1) : 0,
                                                 (c & 4) ? double(src->dims[2] - 1) : 0}));
      for (int ax = 0; ax < 3; ++ax) {
        CHECK(ijk[ax] >= -1e-6);
        CHECK(ijk[ax] <= g.dims[ax] - 1 + 1e-6);
      }
    }
  const auto ijk = g.to_index(a->grid.to_world({5, 6, 7}));
  CHECK(out.a->at(std::llround(ijk[0]), std::llround(ijk[1]), std::llround(ijk[2])) == a->at(5, 6, 7));
  const auto inside_b = g.to_index(bg.to_world({4, 15, 6}));
  CHECK(out.b->at(std::llround(inside_b[0]), std::llround(inside_b[1]), std::llround(inside_b[2])) == Approx(7));
}

TEST_CASE("image.match_intensity maps a rescaled image back onto the fixed image's scale") {
  const auto fixed = ball_image(1, 0, 5);
  const auto moving = ball_image(3.5, 200, 6);  // another scanner: gain and offset
  const auto out = match_intensity_run({moving, fixed, nullptr, nullptr}, {}, null_context());
  // Inside the ball the matched values follow the fixed image's (same noise level after rescaling).
  double diff = 0, before = 0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < fixed->data.size(); ++v) {
    if (fixed->data[v] < 40) continue;
    diff += std::abs(out.matched->data[v] - fixed->data[v]);
    before += std::abs(moving->data[v] - fixed->data[v]);
    ++n;
  }
  CHECK(diff / n < 8);      // the two noise realisations differ by ~4.8 on average
  CHECK(before / n > 300);
  CHECK(out.landmarks->get("fixed_p50").has_value());
}

TEST_CASE("image.match_intensity refuses an image with no contrast") {
  const auto fixed = ball_image(1, 0, 7);
  auto flat = std::make_shared<Image>(fixed->grid);
  std::fill(flat->data.begin(), flat->data.end(), 50.0f);
  CHECK_THROWS_WITH(match_intensity_run({flat, fixed, nullptr, nullptr}, {}, null_context()),
                    "the moving image's foreground has 0 voxels");
}
