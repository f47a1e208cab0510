#include "nodes/denoise/fcm_classify.h"

#include <catch2/catch.hpp>

#include "nodes/denoise/rician.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

double misclassified(const Image& labels, const std::vector<int>& truth) {
  std::size_t wrong = 0;
  for (std::size_t v = 0; v < truth.size(); ++v) wrong += static_cast<int>(labels.data[v]) != truth[v];
  return double(wrong) / double(truth.size());
}

FcmClassifyOut classify(const Image& img, FcmClassifyParams p) {
  return fcm_classify_run({std::make_shared<Image>(img)}, p, null_context());
}

}  // namespace

TEST_CASE("fcm recovers the classes of a noisy piecewise-constant 2D phantom", "[fcm]") {
  std::vector<int> truth;
  const Image clean = test::class_phantom(64, false, 60, 120, 200, &truth);
  const Image noisy = add_rician_noise(clean, 10.0, 3);
  FcmClassifyParams p;
  p.classes = 4;
  const auto out = classify(noisy, p);
  CHECK(misclassified(*out.labels, truth) < 0.01);
  REQUIRE(out.centres->get("classes") == 4);
  // The tissue centres sit near the Rician means sqrt(A^2 + sigma^2); the background near sigma sqrt(pi/2).
  CHECK(*out.centres->get("centre_0") == Approx(12.5).margin(4));
  CHECK(*out.centres->get("centre_1") == Approx(60.8).margin(3));
  CHECK(*out.centres->get("centre_2") == Approx(120.4).margin(3));
  CHECK(*out.centres->get("centre_3") == Approx(200.2).margin(3));
  // The pseudo ground truth is each voxel's class centre.
  for (std::size_t v = 0; v < truth.size(); v += 97)
    CHECK(out.pseudo_truth->data[v] ==
          Approx(*out.centres->get("centre_" + std::to_string(int(out.labels->data[v])))).epsilon(1e-6));
}

TEST_CASE("fcm recovers the classes of a noisy 3D phantom from explicit prototypes", "[fcm]") {
  std::vector<int> truth;
  const Image clean = test::class_phantom(24, true, 60, 120, 200, &truth);
  const Image noisy = add_rician_noise(clean, 12.0, 5);
  FcmClassifyParams p;
  p.prototypes = {0, 50, 100, 150};  // thesis-style prototypes, not the true centres
  const auto out = classify(noisy, p);
  CHECK(misclassified(*out.labels, truth) < 0.01);
}

TEST_CASE("the neighbourhood term of fcm_s reduces misclassification at high noise", "[fcm]") {
  std::vector<int> truth;
  const Image clean = test::class_phantom(64, false, 60, 120, 200, &truth);
  const Image noisy = add_rician_noise(clean, 20.0, 11);
  FcmClassifyParams plain, spatial;
  plain.classes = spatial.classes = 4;
  plain.nu = 0.0;
  spatial.nu = 0.85;
  const double e_plain = misclassified(*classify(noisy, plain).labels, truth);
  const double e_spatial = misclassified(*classify(noisy, spatial).labels, truth);
  CHECK(e_spatial < 0.5 * e_plain);
}

TEST_CASE("fcm refuses a constant image with a fix", "[fcm][errors]") {
  Image flat(test::grid_of(8, 8, 1));
  std::fill(flat.data.begin(), flat.data.end(), 7.0f);
  try {
    classify(flat, {});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "the image is constant (every voxel is 7)");
    CHECK(e.help() == "there is nothing to classify or denoise; check that the right image is connected");
  }
}

TEST_CASE("fcm refuses more classes than distinct intensities", "[fcm][errors]") {
  const Image three = test::class_phantom(16, false, 50, 100, 100);  // values {0, 50, 100}
  FcmClassifyParams p;
  p.classes = 5;
  try {
    classify(three, p);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "the image has only 3 distinct intensities, fewer than the 5 classes asked for");
    CHECK(e.help() == "ask for at most 3 classes (classes or prototypes)");
  }
}
