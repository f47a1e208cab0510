#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "nodes/denoise/gaussian.h"
#include "nodes/denoise/lmmse.h"
#include "nodes/denoise/nlm.h"
#include "nodes/denoise/perona_malik.h"
#include "nodes/denoise/rician.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

// MSE over the object (clean > 0), where the Rician bias of the biased filters is small.
double object_mse(const Image& img, const Image& clean) {
  double s = 0;
  std::int64_t n = 0;
  for (std::size_t v = 0; v < img.data.size(); ++v)
    if (clean.data[v] > 0) s += (double(img.data[v]) - clean.data[v]) * (double(img.data[v]) - clean.data[v]), ++n;
  return s / n;
}

double background_mean(const Image& img, const Image& clean) {
  double s = 0;
  std::int64_t n = 0;
  for (std::size_t v = 0; v < img.data.size(); ++v)
    if (clean.data[v] == 0) s += img.data[v], ++n;
  return s / n;
}

}  // namespace

TEST_CASE("every rival denoiser reduces the mse of a noisy phantom", "[rivals]") {
  const Image clean = test::class_phantom(96, false, 60, 120, 200);
  const double sigma = 12;
  auto noisy = std::make_shared<Image>(add_rician_noise(clean, sigma, 14));
  const double before = object_mse(*noisy, clean);
  PeronaMalikParams adpm, adbl;
  adbl.rule = "adbl";
  adbl.noise_sigma = sigma;
  LmmseParams lm;
  NlmParams nlm, unlm;
  nlm.noise_sigma = unlm.noise_sigma = sigma;
  unlm.unbiased = true;
  const auto ctx = std::cref(null_context());
  CHECK(object_mse(*gaussian_run({noisy}, {}, ctx).denoised, clean) < 0.7 * before);
  // The classical rules are weak (the thesis's Table 3.1 has them near or above the noisy MSE at low noise).
  CHECK(object_mse(*perona_malik_run({noisy}, adpm, ctx).denoised, clean) < 0.9 * before);
  CHECK(object_mse(*perona_malik_run({noisy}, adbl, ctx).denoised, clean) < 0.9 * before);
  CHECK(object_mse(*lmmse_run({noisy}, lm, ctx).denoised, clean) < 0.7 * before);
  CHECK(object_mse(*nlm_run({noisy}, nlm, ctx).denoised, clean) < 0.5 * before);
  CHECK(object_mse(*nlm_run({noisy}, unlm, ctx).denoised, clean) < 0.5 * before);
}

TEST_CASE("unbiased nlm brings the rician background closer to zero than nlm", "[rivals]") {
  const Image clean = test::class_phantom(48, false, 60, 120, 200);
  auto noisy = std::make_shared<Image>(add_rician_noise(clean, 15, 2));
  NlmParams p;
  p.noise_sigma = 15;
  const double biased = background_mean(*nlm_run({noisy}, p, null_context()).denoised, clean);
  p.unbiased = true;
  const double unbiased = background_mean(*nlm_run({noisy}, p, null_context()).denoised, clean);
  CHECK(biased > 15);  // ~ sigma sqrt(pi/2)
  CHECK(unbiased < 0.5 * biased);
}

TEST_CASE("nlm and lmmse work on 3D volumes and leave a constant volume unchanged", "[rivals]") {
  auto flat = std::make_shared<Image>(test::grid_of(9, 8, 7));
  std::fill(flat->data.begin(), flat->data.end(), 80.0f);
  NlmParams p;
  p.noise_sigma = 5;
  p.search_radius_vox = 2;
  p.patch_radius_vox = 1;
  const auto nlm_flat = nlm_run({flat}, p, null_context()).denoised;
  for (float v : nlm_flat->data) CHECK(v == Approx(80.0f));
  // A flat volume has no local variance, so LMMSE returns the bias-corrected level sqrt(80^2 - 2 sigma^2).
  LmmseParams lp;
  lp.noise_sigma = 5.0;
  const auto lmmse_flat = lmmse_run({flat}, lp, null_context()).denoised;
  for (float v : lmmse_flat->data) CHECK(v == Approx(std::sqrt(6350.0)));
  const Image clean = test::class_phantom(20, true, 60, 120, 200);
  auto noisy = std::make_shared<Image>(add_rician_noise(clean, 10, 7));
  CHECK(object_mse(*nlm_run({noisy}, p, null_context()).denoised, clean) < 0.6 * object_mse(*noisy, clean));
  lp.noise_sigma = 10;
  CHECK(object_mse(*lmmse_run({noisy}, lp, null_context()).denoised, clean) < 0.9 * object_mse(*noisy, clean));
}

TEST_CASE("the lmmse noise estimate is close to sigma on a background-dominated image", "[rivals]") {
  const Image clean = test::class_phantom(96, false, 100, 160, 220);
  CHECK(lmmse_noise_estimate(add_rician_noise(clean, 10, 6), 2) == Approx(10).epsilon(0.08));
}

TEST_CASE("the lmmse noise estimate leaves a zero-filled background out", "[rivals]") {
  // The noisy image of the test above beside as many voxels of exact zeros (a masked image's background):
  // with the zeros in the histogram they would be its mode, and sigma would come out near 0.
  const Image noisy = add_rician_noise(test::class_phantom(96, false, 100, 160, 220), 10, 6);
  Image padded(test::grid_of(96, 192, 1));
  std::copy(noisy.data.begin(), noisy.data.end(), padded.data.begin());
  CHECK(lmmse_noise_estimate(padded, 2) == Approx(10).epsilon(0.08));
}

TEST_CASE("the adpm threshold is the 90% point of the gradient magnitude histogram", "[rivals]") {
  // A ramp of slope 2 per voxel has |grad| = 2 everywhere (central differences; one-sided at the border).
  Image ramp(test::grid_of(20, 10, 1));
  for (std::int64_t j = 0; j < 10; ++j)
    for (std::int64_t i = 0; i < 20; ++i) ramp.data[ramp.grid.index(i, j, 0)] = 2.0f * i;
  CHECK(gradient_quantile(ramp, 0.9) == Approx(2.0));
  ramp.grid.spacing = {0.5, 1, 1};
  CHECK(gradient_quantile(ramp, 0.9) == Approx(4.0));
}

TEST_CASE("adbl without a noise level is refused with a fix", "[rivals][errors]") {
  PeronaMalikParams p;
  p.rule = "adbl";
  try {
    perona_malik_run({std::make_shared<Image>(test::grid_of(4, 4, 1))}, p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "rule adbl needs the noise level but noise_sigma is 0");
  }
}
