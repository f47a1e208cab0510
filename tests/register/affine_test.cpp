#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "framework/error.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/interpolate.h"
#include "nodes/image/phantom.h"
#include "nodes/register/affine.h"
#include "nodes/register/affine_model.h"

using namespace mf;
using namespace mf::nodes;

namespace {

std::shared_ptr<Image> phantom(int n, double spacing) {
  image::PhantomParams p;
  p.dims = {n, n, n};
  p.spacing_mm = spacing;
  // Smoothed, so interpolation error does not bias the optimum (its edges are one voxel sharp).
  return std::make_shared<Image>(gaussian_blur(*image::phantom_run({}, p, null_context()).image, spacing));
}

// The moving image M(y) = F(T^-1(y)), so that M(T(x)) = F(x): registration should find T.
std::shared_ptr<Image> moved(const Image& fixed, const registration::AffineModel& model, const std::vector<double>& truth) {
  const auto m = model.matrix(truth);
  // Invert [A | b] by Eigen-free Cramer's rule through Transform sampling: solve via the model's inverse.
  const double a[9] = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) + a[2] * (a[3] * a[7] - a[4] * a[6]);
  const double inv[9] = {(a[4] * a[8] - a[5] * a[7]) / det, (a[2] * a[7] - a[1] * a[8]) / det, (a[1] * a[5] - a[2] * a[4]) / det,
                         (a[5] * a[6] - a[3] * a[8]) / det, (a[0] * a[8] - a[2] * a[6]) / det, (a[2] * a[3] - a[0] * a[5]) / det,
                         (a[3] * a[7] - a[4] * a[6]) / det, (a[1] * a[6] - a[0] * a[7]) / det, (a[0] * a[4] - a[1] * a[3]) / det};
  const double b[3] = {m[3], m[7], m[11]};
  std::array<double, 16> h{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h[4 * r + c] = inv[3 * r + c];
    h[4 * r + 3] = -(inv[3 * r] * b[0] + inv[3 * r + 1] * b[1] + inv[3 * r + 2] * b[2]);
  }
  h[15] = 1;
  return std::make_shared<Image>(warp_image(fixed, fixed.grid, *Transform::affine(h), Interpolation::Cubic, 0.0f));
}

// Largest distance between the two transforms over the object (fixed above 10% of its maximum): where the
// image has no content no registration can tell.
double max_error_mm(const Image& fixed, const Transform& a, const Transform& b) {
  double worst = 0;
  const float level = 0.1f * *std::max_element(fixed.data.begin(), fixed.data.end());
  const Grid& g = fixed.grid;
  for (std::int64_t k = 0; k < g.dims[2]; k += 3)
    for (std::int64_t j = 0; j < g.dims[1]; j += 3)
      for (std::int64_t i = 0; i < g.dims[0]; i += 3) {
        if (fixed.at(i, j, k) <= level) continue;
        const auto x = g.to_world({double(i), double(j), double(k)});
        const auto ya = a.apply(x), yb = b.apply(x);
        worst = std::max(worst, std::hypot(ya[0] - yb[0], ya[1] - yb[1], ya[2] - yb[2]));
      }
  return worst;
}

}  // namespace

TEST_CASE("register.affine recovers a known affine on a phantom within 0.1 voxel") {
  const auto fixed = phantom(64, 2.0);
  registration::AffineModel model;
  model.centre = fixed->grid.to_world({31.5, 31.5, 31.5});
  // 3 mm, -2 mm, 4 mm shift, a few percent of scale and shear.
  const std::vector<double> truth{3, -2, 4, 0.04, 0.02, -0.01, -0.03, 0.05, 0.0, 0.01, -0.02, 0.03};
  const auto moving = moved(*fixed, model, truth);
  const auto expected = Transform::affine(registration::homogeneous(model.matrix(truth)));
  for (const char* metric : {"ssd", "nmi"}) {
    registration::AffineParams p;
    p.metric = metric;
    const auto out = registration::affine_run({fixed, moving, nullptr}, p, null_context());
    INFO(metric << ": metric " << out.stats->get("metric_initial").value() << " -> " << out.stats->get("metric_final").value());
    CHECK(max_error_mm(*fixed, *out.transform, *expected) < 0.1 * 2.0);
    CHECK(out.stats->get("metric_final").value() < out.stats->get("metric_initial").value());
  }
}

TEST_CASE("register.affine with a rigid model recovers a rotation and shift") {
  const auto fixed = phantom(48, 2.5);
  registration::AffineModel model;
  model.kind = registration::AffineKind::Rigid;
  model.centre = fixed->grid.to_world({20, 25, 23});
  const std::vector<double> truth{-4, 2.5, 1, 0.08, -0.05, 0.06};  // about 6 degrees
  const auto moving = moved(*fixed, model, truth);
  registration::AffineParams p;
  p.transform = "rigid";
  p.metric = "sad";
  const auto out = registration::affine_run({fixed, moving, nullptr}, p, null_context());
  CHECK(max_error_mm(*fixed, *out.transform, *Transform::affine(registration::homogeneous(model.matrix(truth)))) < 0.1 * 2.5);
}

TEST_CASE("register.affine refuses a moving image without contrast, an empty mask and images that do not overlap") {
  const auto fixed = phantom(24, 4.0);
  auto flat = std::make_shared<Image>(fixed->grid);
  CHECK_THROWS_WITH(registration::affine_run({fixed, flat, nullptr}, {}, null_context()),
                    "the moving image has no contrast (every voxel is 0.000000)");
  CHECK_THROWS_WITH(registration::affine_run({fixed, fixed, flat}, {}, null_context()), "the fixed mask is empty");
  auto far = std::make_shared<Image>(*fixed);
  far->grid.origin = {1000, 0, 0};
  registration::AffineParams p;
  p.init = "none";
  CHECK_THROWS_WITH(registration::affine_run({fixed, far, nullptr}, p, null_context()),
                    Catch::StartsWith("the images do not overlap after initialisation: 0% of the fixed samples"));
}

TEST_CASE("register.affine backs off a trial step that leaves the overlap instead of failing") {
  // A first step of 200 mm on a 120 mm phantom: the line search's first trial maps the fixed samples
  // outside the moving image. That trial must be refused (and halved), not end the registration.
  const auto fixed = phantom(48, 2.5);
  registration::AffineModel model;
  model.kind = registration::AffineKind::Rigid;
  model.centre = fixed->grid.to_world({23.5, 23.5, 23.5});
  const std::vector<double> truth{3, -2, 1.5, 0.03, 0.0, -0.02};
  const auto moving = moved(*fixed, model, truth);
  registration::AffineParams p;
  p.transform = "rigid";
  p.metric = "sad";
  p.step_mm = 200;
  const auto out = registration::affine_run({fixed, moving, nullptr}, p, null_context());
  CHECK(max_error_mm(*fixed, *out.transform, *Transform::affine(registration::homogeneous(model.matrix(truth)))) < 0.1 * 2.5);
}
