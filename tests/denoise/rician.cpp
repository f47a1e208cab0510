#include "nodes/denoise/rician.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "nodes/denoise/bias_correct.h"
#include "nodes/denoise/synthetic_model.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

TEST_CASE("rician noise on a zero signal is rayleigh with mean sigma sqrt(pi/2)", "[rician]") {
  const Image zero(test::grid_of(200, 200, 1));
  const Image noisy = add_rician_noise(zero, 8.0, 17);
  double sum = 0, sum2 = 0;
  for (float v : noisy.data) sum += v, sum2 += double(v) * v;
  const double n = double(noisy.data.size());
  CHECK(sum / n == Approx(8.0 * std::sqrt(std::numbers::pi / 2)).epsilon(0.01));
  CHECK(sum2 / n == Approx(2 * 64.0).epsilon(0.01));  // E(M^2) = A^2 + 2 sigma^2
}

TEST_CASE("rician noise on a bright signal has E(M^2) = A^2 + 2 sigma^2 for any phase", "[rician]") {
  Image bright(test::grid_of(200, 100, 1));
  std::fill(bright.data.begin(), bright.data.end(), 100.0f);
  for (double phase : {0.0, 1.0}) {
    const Image noisy = add_rician_noise(bright, 20.0, 5, phase);
    double sum2 = 0;
    for (float v : noisy.data) sum2 += double(v) * v;
    CHECK(sum2 / double(noisy.data.size()) == Approx(10000 + 800).epsilon(0.01));
  }
}

TEST_CASE("the synthetic model is deterministic per seed", "[rician]") {
  auto truth = std::make_shared<Image>(test::class_phantom(32, true, 50, 100, 150));
  SyntheticModelParams p;
  p.sigma = 10;
  p.seed = 3;
  const auto a = synthetic_model_run({truth}, p, null_context()).noisy;
  const auto b = synthetic_model_run({truth}, p, null_context()).noisy;
  p.seed = 4;
  const auto c = synthetic_model_run({truth}, p, null_context()).noisy;
  CHECK(a->data == b->data);
  CHECK(a->data != c->data);
}

TEST_CASE("bias correction clamps instead of taking the absolute value", "[rician]") {
  Image img(test::grid_of(3, 1, 1));
  img.data = {10.0f, 5.0f, 0.0f};
  BiasCorrectParams p;
  p.noise_sigma = 5;
  const auto out = bias_correct_run({std::make_shared<Image>(img)}, p, null_context()).corrected;
  CHECK(out->data[0] == Approx(std::sqrt(50.0)));
  CHECK(out->data[1] == 0.0f);  // |25 - 50|^0.5 would be 5
  CHECK(out->data[2] == 0.0f);
  p.noise_sigma = 0;
  CHECK(bias_correct_run({std::make_shared<Image>(img)}, p, null_context()).corrected->data == img.data);
}

TEST_CASE("bias correction removes the rician bias of a flat bright region", "[rician]") {
  Image bright(test::grid_of(100, 100, 1));
  std::fill(bright.data.begin(), bright.data.end(), 50.0f);
  const Image noisy = add_rician_noise(bright, 15.0, 9);
  // The mean of the squares carries the bias; correcting the local average removes it.
  double s2 = 0;
  for (float v : noisy.data) s2 += double(v) * v;
  Image mean_sq(test::grid_of(1, 1, 1));
  mean_sq.data[0] = static_cast<float>(std::sqrt(s2 / double(noisy.data.size())));
  CHECK(bias_correct(mean_sq, 15.0).data[0] == Approx(50.0).epsilon(0.01));
}
