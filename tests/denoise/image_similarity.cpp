#include "nodes/eval/image_similarity.h"

#include <catch2/catch.hpp>

#include "nodes/denoise/rician.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::eval;

namespace {
std::shared_ptr<const Scalars> compare(const Image& a, const Image& ref) {
  return image_similarity_run({std::make_shared<Image>(a), std::make_shared<Image>(ref), nullptr}, {}, null_context())
      .metrics;
}
}  // namespace

TEST_CASE("ssim and qilv equal 1 for identical images", "[similarity]") {
  for (bool three_d : {false, true}) {
    const Image ref = test::class_phantom(three_d ? 20 : 48, three_d, 60, 120, 200);
    const auto m = compare(ref, ref);
    CHECK(*m->get("mse") == 0);
    CHECK(*m->get("psnr") == 999);
    CHECK(*m->get("ssim") == Approx(1.0).margin(1e-6));
    CHECK(*m->get("qilv") == Approx(1.0).margin(1e-6));
    CHECK(*m->get("ssim_masked") == Approx(1.0).margin(1e-6));
    CHECK(*m->get("qilv_masked") == Approx(1.0).margin(1e-6));
  }
}

TEST_CASE("every similarity index drops as the noise grows", "[similarity]") {
  const Image ref = test::class_phantom(64, false, 60, 120, 200);
  const auto low = compare(nodes::denoise::add_rician_noise(ref, 5, 1), ref);
  const auto high = compare(nodes::denoise::add_rician_noise(ref, 20, 1), ref);
  CHECK(*low->get("mse") < *high->get("mse"));
  CHECK(*low->get("psnr") > *high->get("psnr"));
  CHECK(*low->get("ssim") < 1.0);
  CHECK(*low->get("ssim") > *high->get("ssim"));
  CHECK(*low->get("qilv") < 1.0);
  CHECK(*low->get("qilv") > *high->get("qilv"));
}

TEST_CASE("mse and psnr match their definitions and the default mask is reference > 10", "[similarity]") {
  const Image ref = test::class_phantom(32, false, 60, 120, 200);
  Image shifted = ref;
  for (auto& v : shifted.data) v += 3;
  const auto m = compare(shifted, ref);
  CHECK(*m->get("mse") == Approx(9.0));
  CHECK(*m->get("mse_masked") == Approx(9.0));
  CHECK(*m->get("psnr") == Approx(10 * std::log10(255.0 * 255.0 / 9.0)));
  std::int64_t inside = 0;
  for (float v : ref.data) inside += v > 10;
  CHECK(*m->get("masked_voxels") == double(inside));
}

TEST_CASE("qilv is more sensitive to blur than ssim is", "[similarity]") {
  // Blur removes local variance (QILV) more than it changes local means (SSIM's luminance term).
  const Image ref = nodes::denoise::add_rician_noise(test::class_phantom(64, false, 60, 120, 200), 2, 3);
  Image blurred = ref;
  for (std::int64_t j = 0; j < 64; ++j)
    for (std::int64_t i = 1; i < 63; ++i)
      blurred.data[ref.grid.index(i, j, 0)] =
          (ref.at(i - 1, j, 0) + ref.at(i, j, 0) + ref.at(i + 1, j, 0)) / 3.0f;
  const auto m = compare(blurred, ref);
  CHECK(*m->get("qilv") < *m->get("ssim"));
}
