#include "nodes/denoise/noise_estimate.h"

#include <catch2/catch.hpp>

#include "nodes/denoise/fcm_classify.h"
#include "nodes/denoise/rician.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

double estimate(const Image& noisy, int classes = 4) {
  auto img = std::make_shared<Image>(noisy);
  FcmClassifyParams fp;
  fp.classes = classes;
  const auto fcm = fcm_classify_run({img}, fp, null_context());
  return *noise_estimate_run({img, fcm.labels, nullptr}, {}, null_context()).noise->get("sigma");
}

std::string error_of(const NoiseEstimateIn& in, NoiseEstimateParams p = {}) {
  try {
    noise_estimate_run(in, p, null_context());
  } catch (const Error& e) {
    return std::string(e.what()) + " | " + e.help();
  }
  return "no error";
}

}  // namespace

TEST_CASE("the noise estimate is within 3% of the true sigma on synthetic rician data", "[noise]") {
  const Image clean = test::class_phantom(96, false, 100, 160, 220);
  for (double sigma : {5.0, 10.0, 15.0}) {
    INFO("sigma = " << sigma);
    CHECK(estimate(add_rician_noise(clean, sigma, 21)) == Approx(sigma).epsilon(0.03));
  }
}

TEST_CASE("the noise estimate from a background mask is within 3% at high noise", "[noise]") {
  std::vector<int> cls;
  const Image clean = test::class_phantom(96, false, 100, 160, 220, &cls);
  auto noisy = std::make_shared<Image>(add_rician_noise(clean, 25.0, 4));
  auto mask = std::make_shared<Image>(clean.grid);
  for (std::size_t v = 0; v < cls.size(); ++v) mask->data[v] = cls[v] == 0 ? 1.0f : 0.0f;
  const auto out = noise_estimate_run({noisy, nullptr, mask}, {}, null_context());
  CHECK(*out.noise->get("sigma") == Approx(25.0).epsilon(0.03));
}

TEST_CASE("an explicit sigma bypasses the estimate", "[noise]") {
  NoiseEstimateParams p;
  p.sigma = 4.5;
  auto img = std::make_shared<Image>(test::grid_of(4, 4, 1));
  CHECK(*noise_estimate_run({img, nullptr, nullptr}, p, null_context()).noise->get("sigma") == 4.5);
}

TEST_CASE("an image without background gets a clear error", "[noise][errors]") {
  // Tissue everywhere: the lowest class is bright tissue, not Rayleigh noise.
  Image tissue = test::class_phantom(64, false, 150, 200, 250);
  for (auto& v : tissue.data) v += 100;
  auto noisy = std::make_shared<Image>(add_rician_noise(tissue, 10, 2));
  FcmClassifyParams fp;
  fp.classes = 4;
  const auto labels = fcm_classify_run({noisy}, fp, null_context()).labels;
  CHECK_THAT(error_of({noisy, labels, nullptr}),
             Catch::StartsWith("background class 0 (mean ") &&
                 Catch::Contains("does not look like noise on a zero signal") &&
                 Catch::EndsWith("| the image may have no background (air): pass a background mask or an explicit sigma"));
}

TEST_CASE("a zero-filled background is refused", "[noise][errors]") {
  auto img = std::make_shared<Image>(test::class_phantom(32, false, 100, 150, 200));  // noise-free, background 0
  auto labels = std::make_shared<Image>(img->grid);
  for (std::size_t v = 0; v < img->data.size(); ++v) labels->data[v] = img->data[v] > 0 ? 1.0f : 0.0f;
  CHECK_THAT(error_of({img, labels, nullptr}),
             Catch::StartsWith("background class 0 is zero-filled (100% of its voxels are exactly 0)") &&
                 Catch::EndsWith("| give the noise level with sigma, a mask of background that was not zeroed, or "
                                 "zero_background: tissue"));
}

TEST_CASE("the noise estimate without labels or mask says what to connect", "[noise][errors]") {
  auto img = std::make_shared<Image>(test::grid_of(4, 4, 1));
  CHECK(error_of({img, nullptr, nullptr}) ==
        "no background to estimate the noise from | connect labels (e.g. fcm.labels) or a background mask, or give "
        "the noise level with sigma");
}

TEST_CASE("a zero-filled background can fall back to the tissue's local variance", "[noise]") {
  // Gaussian-like noise on bright tissue, the background zeroed as a skull-stripping tool would.
  std::vector<int> cls;
  const Image clean = test::class_phantom(96, false, 100, 160, 220, &cls);
  auto img = std::make_shared<Image>(add_rician_noise(clean, 6, 8));
  for (std::size_t v = 0; v < cls.size(); ++v)
    if (cls[v] == 0) img->data[v] = 0;
  auto labels = std::make_shared<Image>(img->grid);
  for (std::size_t v = 0; v < cls.size(); ++v) labels->data[v] = cls[v] == 0 ? 0.0f : 1.0f;
  NoiseEstimateParams p;
  p.zero_background = "tissue";
  const auto out = noise_estimate_run({img, labels, nullptr}, p, null_context()).noise;
  CHECK(*out->get("zero_filled") == 1);
  CHECK(*out->get("sigma") == Approx(6.0).epsilon(0.1));
}

TEST_CASE("air that FCM split between two interleaved classes is still found", "[noise]") {
  // As FCM does on icbm152 at sigma 25: the air's voxels alternate between labels 0 and 1, so no 5^d window
  // is mostly class 0; the background grows to classes 0..1.
  const Image clean = test::class_phantom(96, false, 100, 150, 200);
  const double sigma = 25;
  auto noisy = std::make_shared<Image>(add_rician_noise(clean, sigma, 11));
  auto labels = std::make_shared<Image>(clean.grid);
  for (std::size_t v = 0; v < clean.data.size(); ++v)
    labels->data[v] = clean.data[v] > 0 ? 2.0f : static_cast<float>(v % 2);
  const auto noise = noise_estimate_run({noisy, labels, nullptr}, {}, null_context()).noise;
  CHECK(*noise->get("sigma") == Approx(sigma).epsilon(0.03));
  CHECK(*noise->get("background_voxels") > 1000);
}
