#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/image/phantom.h"
#include "nodes/register/ffd_level.h"
#include "nodes/register/pmi.h"
#include "nodes/transform/jacobian.h"

using namespace mf;
using namespace mf::nodes;

namespace {

struct Pair {
  std::shared_ptr<const Image> fixed, moving;
  std::shared_ptr<const Field> truth;  // fixed(x) = moving(x + truth(x))
};

Pair known_field_pair() {
  image::PhantomParams p;
  p.dims = {40, 40, 40};
  p.spacing_mm = 3;
  p.deform_mm = 6;
  const auto deformed = image::phantom_run({}, p, null_context());
  p.deform_mm = 0;
  return {deformed.image, image::phantom_run({}, p, null_context()).image, deformed.displacement};
}

// Mean |T(x) - x - u(x)| over the object (fixed above 0.05).
double mean_field_error(const Pair& pair, const Transform& t) {
  const auto f = t.to_field(pair.fixed->grid);
  double sum = 0;
  std::int64_t n = 0;
  for (std::int64_t v = 0; v < pair.fixed->grid.voxel_count(); ++v) {
    if (pair.fixed->data[v] <= 0.05f) continue;
    double e = 0;
    for (int a = 0; a < 3; ++a) e += std::pow(f->data[3 * v + a] - pair.truth->data[3 * v + a], 2);
    sum += std::sqrt(e);
    ++n;
  }
  return sum / static_cast<double>(n);
}

}  // namespace

TEST_CASE("register.ffd_level reduces the metric and the field error on a known-field phantom, without folding") {
  const Pair pair = known_field_pair();
  registration::FfdLevelParams p;
  p.spacing_mm = 24;
  const auto identity = std::make_shared<Transform>();
  const auto out = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  const double before = mean_field_error(pair, *identity), after = mean_field_error(pair, *out.transform);
  INFO("field error " << before << " -> " << after << " mm");
  CHECK(after < 0.75 * before);
  CHECK(out.stats->get("metric_after").value() < 0.7 * out.stats->get("metric_before").value());
  REQUIRE(out.transform->elements.size() == 5);  // one elementary FFD per cycle
  for (int c = 0; c < 5; ++c) {
    const std::string k = "cycle" + std::to_string(c) + "_";
    CHECK(out.stats->get(k + "lower_bound").value() <= out.stats->get(k + "energy").value() + 1e-6);
  }
  // The exact Jacobian of the whole composition is positive everywhere.
  const auto jac = transform::jacobian_run({out.transform, pair.fixed, nullptr}, {}, null_context());
  CHECK(jac.stats->get("min_det").value() > 0);
  CHECK(out.stats->get("fold_fraction").value() == 0);
  // A second, finer level continues from the first and improves further.
  p.spacing_mm = 12;
  const auto finer = registration::ffd_level_run({pair.fixed, pair.moving, out.transform, nullptr}, p, null_context());
  CHECK(mean_field_error(pair, *finer.transform) < after);
  CHECK(finer.transform->elements.size() == 10);
}

TEST_CASE("register.ffd_level with pointwise MI registers a pair whose intensities are inverted") {
  const Pair pair = known_field_pair();
  // Another "modality": the moving image's intensities reversed, so SAD would pull the wrong way.
  auto inverted = std::make_shared<Image>(*pair.moving);
  for (float& v : inverted->data) v = 2.0f - 1.5f * v;
  const Pair multi{pair.fixed, inverted, pair.truth};
  registration::FfdLevelParams p;
  p.spacing_mm = 24;
  p.metric = "mi";
  p.lambda = 1;
  const auto identity = std::make_shared<Transform>();
  const auto out = registration::ffd_level_run({multi.fixed, multi.moving, identity, nullptr}, p, null_context());
  const double before = mean_field_error(multi, *identity), after = mean_field_error(multi, *out.transform);
  INFO("field error " << before << " -> " << after << " mm");
  CHECK(after < 0.75 * before);
  CHECK(out.stats->get("metric_after").value() < out.stats->get("metric_before").value());  // global NMI, lower is better
  CHECK(out.stats->get("fold_fraction").value() == 0);
}

TEST_CASE("the pointwise MI table favours the intensity pairs the images share, and averages to -MI") {
  const Pair pair = known_field_pair();
  auto inverted = std::make_shared<Image>(*pair.fixed);
  for (float& v : inverted->data) v = 2.0f - 1.5f * v;
  const registration::PmiTable pmi(*pair.fixed, *inverted, nullptr);
  const auto [lo, hi] = std::minmax_element(pair.fixed->data.begin(), pair.fixed->data.end());
  // Background with background and object with object cost less than the crossed pairs.
  const float f_bg = *lo, f_obj = *hi, m_bg = 2.0f - 1.5f * f_bg, m_obj = 2.0f - 1.5f * f_obj;
  CHECK(pmi(f_bg, m_bg) < pmi(f_bg, m_obj));
  CHECK(pmi(f_obj, m_obj) < pmi(f_obj, m_bg));
  double mean = 0;
  for (std::size_t v = 0; v < pair.fixed->data.size(); ++v) mean += pmi(pair.fixed->data[v], inverted->data[v]);
  mean /= static_cast<double>(pair.fixed->data.size());
  CHECK(mean < -0.1);  // -MI of two images in one-to-one correspondence: clearly below 0 (independence)
}

TEST_CASE("register.ffd_level with the tree solver also registers, at an energy no lower than TRW-S's") {
  const Pair pair = known_field_pair();
  registration::FfdLevelParams p;
  p.spacing_mm = 24;
  p.cycles = 1;
  const auto identity = std::make_shared<Transform>();
  const auto trws = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  p.solver = "tree";
  const auto tree = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  CHECK(tree.stats->get("cycle0_energy").value() >= trws.stats->get("cycle0_lower_bound").value() - 1e-6);
  CHECK(tree.stats->get("metric_after").value() < tree.stats->get("metric_before").value());
}

TEST_CASE("register.ffd_level refuses a spacing too coarse for the image, a folding start and a flat moving image") {
  const Pair pair = known_field_pair();
  registration::FfdLevelParams p;
  p.spacing_mm = 60;
  try {
    registration::ffd_level_run({pair.fixed, pair.moving, nullptr, nullptr}, p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "spacing_mm 60 leaves 3 control points along axis 0 of the fixed image (117 mm)");
    CHECK(e.help() == "use at most 39 mm, so at least 4 control points span every axis");
  }
  p.spacing_mm = 24;
  const auto mirror = Transform::affine({-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  CHECK_THROWS_WITH(registration::ffd_level_run({pair.fixed, pair.moving, mirror, nullptr}, p, null_context()),
                    Catch::StartsWith("the incoming transform folds (det J = -1 at "));
  auto flat = std::make_shared<Image>(pair.moving->grid);
  CHECK_THROWS_WITH(registration::ffd_level_run({pair.fixed, flat, nullptr, nullptr}, p, null_context()),
                    "the moving image has no contrast (every voxel is 0.000000)");
  CHECK_THROWS_WITH(registration::ffd_level_run({pair.fixed, pair.moving, nullptr, flat}, p, null_context()),
                    "the fixed mask is empty at the working resolution");
}

TEST_CASE("register.ffd_level's continuous refinement lowers the energy and the field error, within its bounds") {
  const Pair pair = known_field_pair();
  registration::FfdLevelParams p;
  p.spacing_mm = 24;
  p.lambda = 20;
  const auto identity = std::make_shared<Transform>();
  const auto discrete = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  p.refine_iterations = 30;
  p.refine_samples = 20000;
  const auto refined = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  // The same cycles, then one more elementary FFD.
  REQUIRE(refined.transform->elements.size() == discrete.transform->elements.size() + 1);
  const auto& stats = *refined.stats;
  INFO("refinement energy " << stats.get("refine_energy_before").value() << " -> " << stats.get("refine_energy_after").value());
  CHECK(stats.get("refine_energy_after").value() < 0.98 * stats.get("refine_energy_before").value());
  CHECK(stats.get("refine_iterations").value() > 0);
  CHECK(refined.stats->get("metric_after").value() < discrete.stats->get("metric_after").value());
  const double e_discrete = mean_field_error(pair, *discrete.transform), e_refined = mean_field_error(pair, *refined.transform);
  INFO("field error " << e_discrete << " -> " << e_refined << " mm");
  CHECK(e_refined < e_discrete);
  // Its coefficients stay within 0.4 spacing, so it is diffeomorphic; the whole chain does not fold.
  const auto& ffd = *refined.transform->elements.front().bspline;
  double largest = 0;
  for (double c : ffd.coefficients) largest = std::max(largest, std::abs(c));
  CHECK(largest > 0);
  CHECK(largest <= 0.4 * 24 + 1e-9);
  const auto jac = transform::jacobian_run({refined.transform, pair.fixed, nullptr}, {}, null_context());
  CHECK(jac.stats->get("min_det").value() > 0);
  // Its samples are drawn from a fixed seed: the same inputs give the same transform.
  const auto again = registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context());
  CHECK(again.transform->digest() == refined.transform->digest());
  // It has no NMI or NCC form: a clear error rather than a silent skip.
  p.metric = "nmi";
  CHECK_THROWS_WITH(registration::ffd_level_run({pair.fixed, pair.moving, identity, nullptr}, p, null_context()),
                    "refine_iterations is set but metric is nmi: the continuous refinement has sad and ssd only");
}

TEST_CASE("register.ffd_level's working grid is never finer than the fixed image") {
  const Pair pair = known_field_pair();  // 3 mm voxels
  registration::FfdLevelParams p;
  p.spacing_mm = 24;
  p.cycles = 1;
  for (const auto& [asked, used] : {std::pair{1.0, 3.0}, std::pair{4.0, 4.0}, std::pair{0.0, 4.8}}) {
    p.working_spacing_mm = asked;
    const auto out = registration::ffd_level_run({pair.fixed, pair.moving, nullptr, nullptr}, p, null_context());
    CHECK(out.stats->get("working_spacing_mm").value() == Approx(used));
    CHECK(out.warped->grid.spacing[0] == Approx(used));
  }
}

TEST_CASE("register.ffd_level's smoothing_mm smooths the working images to its scale, never below the working grid's") {
  Grid g;
  g.dims = {30, 30, 30};
  g.spacing = {2, 2, 2};
  auto noise = [&](unsigned seed) {
    auto img = std::make_shared<Image>(g);
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(100, 10);
    for (auto& v : img->data) v = n(rng);
    return img;
  };
  const auto fixed = noise(1), moving = noise(2);
  registration::FfdLevelParams p;
  p.spacing_mm = 20;
  p.cycles = 1;
  p.max_displacement = 0.01;  // the warped output is then the moving working image, to 0.2 mm
  p.working_spacing_mm = 2;
  auto spread = [&](double smoothing) {
    p.smoothing_mm = smoothing;
    const auto out = registration::ffd_level_run({fixed, moving, nullptr, nullptr}, p, null_context());
    CHECK(out.stats->get("smoothing_mm").value() == Approx(std::max(2.0, smoothing)));
    double s = 0, s2 = 0;
    for (float v : out.warped->data) s += v, s2 += double(v) * v;
    const double n = static_cast<double>(out.warped->data.size());
    return std::sqrt(s2 / n - (s / n) * (s / n));
  };
  const double none = spread(0), below = spread(1), eight = spread(8);
  INFO("noise sd " << none << " / " << below << " / " << eight);
  CHECK(none > 9);
  CHECK(below == Approx(none));
  // sigma = sqrt(8^2 - 2^2) / 2 = 3.9 mm, 1.9 voxels: white noise keeps about (2 sqrt(pi) 1.9)^-1.5 of its sd.
  CHECK(eight < 0.15 * none);
  CHECK(eight > 0.03 * none);
}
