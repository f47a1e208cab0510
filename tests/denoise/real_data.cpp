// The denoising chain on real data (colin27 from ../shared/data); skipped with a message when it is absent.
#include <catch2/catch.hpp>
#include <filesystem>

#include "framework/registry.h"
#include "nodes/denoise/fcm_classify.h"
#include "nodes/denoise/noise_estimate.h"
#include "nodes/denoise/optimise_parameters.h"
#include "nodes/denoise/rician.h"
#include "nodes/register_all.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

TEST_CASE("on the colin27 mid-axial slice the noise estimate is within 3% and a zeroed background is handled", "[real]") {
  const std::filesystem::path file = std::filesystem::path(MF_SHARED_DATA) / "mr/colin27_t1.nii.gz";
  if (!std::filesystem::exists(file)) {
    WARN("skipped: " << file.string() << " is absent (../shared/data is not part of a fresh clone)");
    return;
  }
  Registry registry;
  register_builtin(registry);
  const auto volume = std::dynamic_pointer_cast<const Image>(registry.reader_for(Image::kTypeName, file)->read(file, {}));
  REQUIRE(volume);
  const Image truth = optimisation_region(*volume, "axial_slice", -1, 0);
  for (double sigma : {10.0, 25.0}) {
    INFO("sigma = " << sigma);
    auto noisy = std::make_shared<Image>(add_rician_noise(truth, sigma, 77));
    const auto fcm = fcm_classify_run({noisy}, {}, null_context());
    const double estimate = *noise_estimate_run({noisy, fcm.labels, nullptr}, {}, null_context()).noise->get("sigma");
    CHECK(estimate == Approx(sigma).epsilon(0.03));
  }
  // colin27 itself has a zeroed background: refused by default, measured in the tissue on request
  // (an average of 27 scans: little noise left).
  auto raw = std::make_shared<Image>(truth);
  const auto raw_fcm = fcm_classify_run({raw}, {}, null_context());
  CHECK_THROWS_AS(noise_estimate_run({raw, raw_fcm.labels, nullptr}, {}, null_context()), Error);
  NoiseEstimateParams p;
  p.zero_background = "tissue";
  const double tissue = *noise_estimate_run({raw, raw_fcm.labels, nullptr}, p, null_context()).noise->get("sigma");
  INFO("tissue sigma " << tissue);
  CHECK(tissue > 0);
  CHECK(tissue < 5);
}
