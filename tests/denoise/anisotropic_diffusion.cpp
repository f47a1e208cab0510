#include "nodes/denoise/anisotropic_diffusion.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "nodes/denoise/diffusion.h"
#include "nodes/denoise/rician.h"
#include "nodes/image/gaussian.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

// Residual sd in the flat interior of each half of a step image (columns away from the edge and border).
double flat_sd(const Image& img, const Image& clean) {
  const auto n = img.grid.dims[0];
  double s = 0;
  std::int64_t c = 0;
  for (std::int64_t j = 24; j < n - 24; ++j)
    for (std::int64_t i = 24; i < n - 24; ++i) {
      if (std::abs(i - n / 2) < 24) continue;
      const double d = img.at(i, j, 0) - clean.at(i, j, 0);
      s += d * d;
      ++c;
    }
  return std::sqrt(s / c);
}

// Mean squared error within 3 columns of the edge: what blurring the edge costs.
double edge_mse(const Image& img, const Image& clean) {
  const auto n = img.grid.dims[0];
  double s = 0;
  std::int64_t c = 0;
  for (std::int64_t j = 4; j < n - 4; ++j)
    for (std::int64_t i = n / 2 - 3; i < n / 2 + 3; ++i) {
      const double d = img.at(i, j, 0) - clean.at(i, j, 0);
      s += d * d;
      ++c;
    }
  return s / c;
}

}  // namespace

TEST_CASE("weickert's constant puts the flux maximum s g(s) at lambda", "[diffusion]") {
  CHECK(weickert_constant(4) == Approx(3.31488).margin(1e-5));
  CHECK(weickert_constant(1) == Approx(1.25643).margin(1e-5));
  CHECK(weickert_constant(2) == Approx(2.33666).margin(1e-5));
  CHECK(weickert_constant(3) == Approx(2.91830).margin(1e-5));
  for (int m : {1, 2, 3, 4}) {
    double best_s = 0, best = -1;
    for (double s = 0.01; s < 5; s += 0.0005) {
      const double flux = s * diffusivity(Diffusivity::weickert, s, 2.0, m);
      if (flux > best) best = flux, best_s = s;
    }
    INFO("m = " << m);
    CHECK(best_s == Approx(2.0).margin(2e-3));
  }
}

TEST_CASE("anisotropic diffusion reduces the mse of a noisy phantom in 2D and 3D", "[diffusion]") {
  for (const char* scheme : {"aos", "explicit"})
    for (bool three_d : {false, true}) {
      const Image clean = test::class_phantom(three_d ? 24 : 64, three_d, 60, 120, 200);
      const Image noisy = add_rician_noise(clean, 10, 8);
      AnisotropicDiffusionParams p;
      p.lambda0 = 10;
      p.sigma0_mm = 1;
      p.m = 4;  // the thesis's schedule (m 4, beta 10), for which this lambda0 suits sigma 10
      p.beta_mm2 = 10;
      p.scheme = scheme;
      const auto out = anisotropic_diffusion_run({std::make_shared<Image>(noisy)}, p, null_context()).denoised;
      const Image corrected = bias_correct(*out, 10);
      INFO(scheme << ", 3D: " << three_d << ": mse " << test::mse(corrected, clean) << " from "
                  << test::mse(bias_correct(noisy, 10), clean));
      // At this fixed lambda0 AOS's 5 mm^2 steps blur the 6-voxel cube of the 3D phantom more than the explicit
      // scheme's 1/6 mm^2 ones (mse ratio 0.31 vs 0.11); with optimised parameters on colin27 AOS is the better.
      CHECK(test::mse(corrected, clean) < 0.35 * test::mse(bias_correct(noisy, 10), clean));
    }
}

TEST_CASE("anisotropic diffusion keeps a step edge sharper than a gaussian of the same noise reduction", "[diffusion]") {
  // Additive Gaussian noise: the Rician bias would put a floor under both residuals.
  const Image clean = test::step_image(160, 50, 150);
  Image noisy = clean;
  for (std::size_t v = 0; v < noisy.data.size(); ++v) {
    double z1, z2;
    normal_pair(12, v, z1, z2);
    noisy.data[v] += static_cast<float>(10 * z1);
  }
  for (const char* scheme : {"aos", "explicit"}) {
    INFO(scheme);
    AnisotropicDiffusionParams p;
    p.lambda0 = 8;
    p.sigma0_mm = 1;
    p.scheme = scheme;
    p.dt_mm2 = 1;
    p.max_time_mm2 = 4;  // a moderate smoothing that a Gaussian inside the test's window can match
    if (p.scheme == "explicit") p.dt_mm2 = 0;
    const Image ad = *anisotropic_diffusion_run({std::make_shared<Image>(noisy)}, p, null_context()).denoised;
    const double target = flat_sd(ad, clean);
    REQUIRE(target < 0.5 * flat_sd(noisy, clean));
    // The Gaussian width with the same flat-region residual (bisection: residual falls as the width grows).
    double lo = 0.1, hi = 7.5;  // 3 sigma stays clear of the edge and the border
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (flat_sd(gaussian_blur(noisy, mid), clean) > target ? lo : hi) = mid;
    }
    const Image gauss = gaussian_blur(noisy, hi);
    CHECK(flat_sd(gauss, clean) <= target * 1.01);
    CHECK(edge_mse(ad, clean) < 0.25 * edge_mse(gauss, clean));
  }
}

TEST_CASE("a constant image is left unchanged by diffusion", "[diffusion]") {
  Image flat(test::grid_of(16, 12, 8));
  std::fill(flat.data.begin(), flat.data.end(), 42.0f);
  for (const char* scheme : {"aos", "explicit"}) {
    AnisotropicDiffusionParams p;
    p.scheme = scheme;
    const auto out = anisotropic_diffusion_run({std::make_shared<Image>(flat)}, p, null_context()).denoised;
    INFO(scheme);
    for (float v : out->data) REQUIRE(v == Approx(42.0f).margin(1e-4));
  }
}

TEST_CASE("the explicit scheme at the stable step never leaves the input range", "[diffusion]") {
  const Image noisy = add_rician_noise(test::class_phantom(20, true, 60, 120, 200), 20, 3);
  const auto [lo, hi] = std::minmax_element(noisy.data.begin(), noisy.data.end());
  DiffusionSchedule s;
  s.scheme = "explicit";
  s.lambda0 = 30;
  s.sigma0_mm = 0;  // no regularisation: the hardest case for the maximum principle
  s.tolerance = 0;
  s.max_time_mm2 = 5;
  const Image out = diffuse(noisy, s, null_context());
  const auto [olo, ohi] = std::minmax_element(out.data.begin(), out.data.end());
  CHECK(*olo >= *lo - 1e-3f);
  CHECK(*ohi <= *hi + 1e-3f);
  CHECK(stable_time_step(noisy.grid) == Approx(1.0 / 6));
  CHECK(stable_time_step(test::grid_of(8, 8, 1)) == Approx(0.25));
}

TEST_CASE("the aos scheme never leaves the input range, even at steps 60 times the explicit limit", "[diffusion]") {
  for (bool three_d : {false, true}) {
    const Image noisy = add_rician_noise(test::class_phantom(three_d ? 20 : 48, three_d, 60, 120, 200), 20, 3);
    const auto [lo, hi] = std::minmax_element(noisy.data.begin(), noisy.data.end());
    for (double dt : {1.0, 10.0}) {
      DiffusionSchedule s;
      s.scheme = "aos";
      s.lambda0 = 30;
      s.sigma0_mm = 0;
      s.tolerance = 0;
      s.dt_mm2 = dt;
      s.max_time_mm2 = 20;
      const Image out = diffuse(noisy, s, null_context());
      const auto [olo, ohi] = std::minmax_element(out.data.begin(), out.data.end());
      INFO("3D " << three_d << " dt " << dt);
      CHECK(*olo >= *lo - 1e-3f);
      CHECK(*ohi <= *hi + 1e-3f);
      CHECK(*ohi - *olo < *hi - *lo);  // and it did smooth
    }
  }
}

TEST_CASE("aos at a small step follows the explicit scheme", "[diffusion]") {
  const Image noisy = add_rician_noise(test::class_phantom(20, true, 60, 120, 200), 10, 5);
  DiffusionSchedule s;
  s.scheme = "explicit";
  s.lambda0 = 10;
  s.m = 4;
  s.tolerance = 0;
  s.max_time_mm2 = 2;
  s.dt_mm2 = 0.02;
  const Image ex = diffuse(noisy, s, null_context());
  s.scheme = "aos";
  const Image aos = diffuse(noisy, s, null_context());
  s.dt_mm2 = 1;
  const Image coarse = diffuse(noisy, s, null_context());
  const double change = test::mse(ex, noisy), gap = test::mse(aos, ex), coarse_gap = test::mse(coarse, ex);
  INFO("mse explicit-noisy " << change << ", aos(0.02)-explicit " << gap << ", aos(1)-explicit " << coarse_gap);
  CHECK(gap < 1e-3 * change);
  CHECK(coarse_gap > gap);  // the splitting error grows with the step
  CHECK(coarse_gap < 0.05 * change);
}

TEST_CASE("diffusion conserves the mean (no flux across the border)", "[diffusion]") {
  for (bool three_d : {false, true})
    for (const char* scheme : {"explicit", "aos"}) {
      const Image noisy = add_rician_noise(test::class_phantom(three_d ? 20 : 32, three_d, 60, 120, 200), 15, 6);
      DiffusionSchedule s;
      s.lambda0 = 20;
      s.scheme = scheme;
      const Image out = diffuse(noisy, s, null_context());
      double a = 0, b = 0;
      for (std::size_t v = 0; v < out.data.size(); ++v) a += noisy.data[v], b += out.data[v];
      INFO("3D " << three_d << " " << scheme);
      CHECK(b == Approx(a).epsilon(1e-5));
    }
}

TEST_CASE("diffusion stops at convergence before max_time_mm2", "[diffusion]") {
  const Image noisy = add_rician_noise(test::class_phantom(32, false, 60, 120, 200), 10, 6);
  DiffusionSchedule s;
  s.scheme = "explicit";
  s.lambda0 = 10;
  s.max_time_mm2 = 1000;
  s.max_iterations = 100000;
  DiffusionStats st;
  diffuse(noisy, s, null_context(), &st);
  CHECK(st.converged);
  CHECK(st.time < 200);
}

TEST_CASE("a time step above the stable limit is refused by the explicit scheme", "[diffusion][errors]") {
  AnisotropicDiffusionParams p;
  p.scheme = "explicit";
  p.dt_mm2 = 0.3;
  auto img = std::make_shared<Image>(test::grid_of(8, 8, 1));
  try {
    anisotropic_diffusion_run({img}, p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "time step dt_mm2 = 0.3 exceeds the stable limit 0.25 mm^2 of the explicit scheme on this grid");
    CHECK(e.help() == "use dt_mm2: 0 (the stable limit), a smaller step, or scheme: aos, which is stable for any step");
  }
  p.scheme = "aos";
  CHECK_NOTHROW(anisotropic_diffusion_run({img}, p, null_context()));
}

TEST_CASE("the diffusion kernel refuses a scheme it does not know", "[diffusion][errors]") {
  DiffusionSchedule s;
  s.scheme = "AOS";
  try {
    diffuse(Image(test::grid_of(8, 8, 1)), s, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "unknown diffusion scheme 'AOS'");
    CHECK(e.help() == "use scheme: aos or scheme: explicit");
  }
}
