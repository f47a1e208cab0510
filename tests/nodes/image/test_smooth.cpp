// nodes/image/smooth.cpp: the node is the Gaussian kernel with a width in millimetres.
#include "nodes/image/smooth.h"

#include <catch2/catch.hpp>

#include "nodes/image/gaussian.h"

namespace mf::nodes::image {

TEST_CASE("image.smooth is gaussian_blur with sigma_mm", "[smooth]") {
  Grid g;
  g.dims = {9, 8, 7};
  g.spacing = {1, 2, 0.5};
  auto img = std::make_shared<Image>(g);
  for (std::size_t v = 0; v < img->data.size(); ++v) img->data[v] = static_cast<float>((v * 37) % 11);
  SmoothParams p;
  p.sigma_mm = 1.5;
  const auto out = smooth_run({img}, p, null_context()).smoothed;
  CHECK(out->data == gaussian_blur(*img, 1.5).data);
  CHECK(out->grid.same_geometry(g, 0));
  p.sigma_mm = 0;
  CHECK(smooth_run({img}, p, null_context()).smoothed->data == img->data);
}

TEST_CASE("image.smooth declares sigma_mm in mm with its range", "[smooth]") {
  const NodeType t = smooth_node();
  CHECK(t.id == "image.smooth");
  REQUIRE(t.params.size() == 1);
  CHECK(t.params[0].name == "sigma_mm");
  CHECK(t.params[0].unit == "mm");
  CHECK(t.params[0].range.min == 0.0);
  CHECK(t.params[0].range.max == 100.0);
  CHECK(std::get<double>(t.params[0].default_value) == 1.0);
}

}  // namespace mf::nodes::image
