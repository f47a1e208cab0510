// Kernels must give bit-identical results for every thread count (results enter content digests).
#include <catch2/catch.hpp>
#include <cmath>
#include <tbb/global_control.h>

#include "nodes/denoise/diffusion.h"
#include "nodes/denoise/fast_math.h"
#include "nodes/denoise/fcm.h"
#include "nodes/denoise/nlm.h"
#include "nodes/denoise/rician.h"
#include "nodes/filter/median.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

struct Outputs {
  std::vector<float> diffused, diffused_aos, labels, nlm, median;
  std::vector<double> centres;
};

Outputs run_all(int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const Image noisy = add_rician_noise(test::class_phantom(28, true, 60, 120, 200), 12, 9);
  Outputs o;
  DiffusionSchedule s;
  s.scheme = "explicit";
  s.lambda0 = 5;
  o.diffused = diffuse(noisy, s, null_context()).data;
  s.scheme = "aos";
  o.diffused_aos = diffuse(noisy, s, null_context()).data;
  const FcmResult f = fcm_s(noisy, spread_prototypes(noisy, 4), {}, null_context());
  o.labels = f.labels.data;
  o.centres = f.centres;
  NlmParams np;
  np.noise_sigma = 12;
  np.search_radius_vox = 2;
  np.patch_radius_vox = 1;
  o.nlm = nlm_run({std::make_shared<Image>(noisy)}, np, null_context()).denoised->data;
  o.median = nodes::filter::median3(noisy).data;
  return o;
}

}  // namespace

TEST_CASE("diffusion, fcm, nlm and the median give identical results on 1 and 2 threads", "[determinism]") {
  const Outputs one = run_all(1), two = run_all(2);
  CHECK(one.diffused == two.diffused);
  CHECK(one.diffused_aos == two.diffused_aos);
  CHECK(one.labels == two.labels);
  CHECK(one.centres == two.centres);
  CHECK(one.nlm == two.nlm);
  CHECK(one.median == two.median);
}

TEST_CASE("the vectorised exp is accurate to 5e-6 relative over its range, 1e-6 near 0", "[determinism]") {
  const float floor = opaque(kExpFloor);
  double worst = 0, worst_near = 0;
  for (double x = -87.0; x <= 0.0; x += 0.0137) {
    const float xf = static_cast<float>(x);
    const double ref = std::exp(static_cast<double>(xf)), got = exp_neg(xf, floor);
    worst = std::max(worst, std::abs(got - ref) / ref);
    if (x > -10) worst_near = std::max(worst_near, std::abs(got - ref) / ref);
  }
  CHECK(worst < 5e-6);
  CHECK(worst_near < 1e-6);
  CHECK(exp_neg(-1e30f, floor) == Approx(std::exp(-87.0)));
  CHECK(exp_neg(0.0f, floor) == 1.0f);
}
