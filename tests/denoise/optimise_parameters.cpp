#include "nodes/denoise/optimise_parameters.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <mutex>

#include "nodes/denoise/anisotropic_diffusion.h"
#include "nodes/denoise/diffusion.h"
#include "nodes/denoise/model_search.h"
#include "nodes/denoise/nelder_mead.h"
#include "nodes/denoise/rician.h"
#include "nodes/denoise/sure.h"
#include "nodes/filter/median.h"
#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::denoise;

namespace {

class RecordingContext : public Context {
 public:
  void log(std::string_view m) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    lines.emplace_back(m);
  }
  mutable std::vector<std::string> lines;

 private:
  mutable std::mutex mutex_;
};

}  // namespace

TEST_CASE("nelder-mead finds the minimum of a shifted quadratic inside its bounds", "[optimise]") {
  auto f = [](const std::vector<double>& x) { return (x[0] - 1) * (x[0] - 1) + 3 * (x[1] - 2) * (x[1] - 2) + x[0] * x[1] * 0.5; };
  // Analytic minimum of 2(x-1) + 0.5y = 0, 6(y-2) + 0.5x = 0.
  const double y = (12 - 0.5) / (6 - 0.125), x = 1 - 0.25 * y;
  const auto r = nelder_mead(f, {0, 0}, {1, 1}, {-10, -10}, {10, 10}, 500, 1e-12, 1e-7);
  CHECK(r.converged);
  CHECK(r.x[0] == Approx(x).margin(1e-4));
  CHECK(r.x[1] == Approx(y).margin(1e-4));
}

TEST_CASE("nelder-mead respects its bounds", "[optimise]") {
  auto f = [](const std::vector<double>& x) { return (x[0] - 5) * (x[0] - 5) + x[1] * x[1]; };
  const auto r = nelder_mead(f, {0, 1}, {0.5, 0.5}, {-1, -1}, {2, 1}, 500, 1e-12, 1e-8);
  CHECK(r.x[0] == Approx(2).margin(1e-6));
  CHECK(r.x[1] == Approx(0).margin(1e-4));
}

TEST_CASE("the optimiser finds the known optimum of a synthetic case", "[optimise]") {
  const Image truth = test::class_phantom(40, false, 60, 120, 200);
  const double sigma = 12;
  const Image noisy = add_rician_noise(truth, sigma, 31);
  // Brute force on a fine grid: the known optimum.
  double best = 1e300;
  for (int i = 0; i <= 24; ++i)
    for (int j = 0; j <= 12; ++j) {
      DiffusionSchedule s;
      s.scheme = "aos";  // the optimiser's default
      s.lambda0 = sigma * 0.03 * std::pow(100.0, i / 24.0);  // the optimiser's default search range
      s.sigma0_mm = 4.0 * j / 12;
      best = std::min(best, test::mse(bias_correct(diffuse(noisy, s, null_context()), sigma), truth));
    }
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 4;
  const auto out = optimise_parameters_run({std::make_shared<Image>(noisy), std::make_shared<Image>(truth), nullptr}, p,
                                           null_context()).params;
  CHECK(*out->get("mse") <= best * 1.02);
  CHECK(*out->get("improved") == 1);
  // The reported MSE is the MSE of the reported parameters.
  DiffusionSchedule s;
  s.scheme = "aos";
  s.lambda0 = *out->get("lambda0");
  s.sigma0_mm = *out->get("sigma0");
  CHECK(test::mse(bias_correct(diffuse(noisy, s, null_context()), sigma), truth) == Approx(*out->get("mse")).epsilon(1e-6));
}

TEST_CASE("with median_threshold the optimiser scores the median-filtered chain output", "[optimise]") {
  const Image truth = test::class_phantom(40, false, 60, 120, 200);
  const double sigma = 12;
  const Image noisy = add_rician_noise(truth, sigma, 32);
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 3;
  p.max_evaluations = 15;
  p.median_threshold = 5;
  const auto out = optimise_parameters_run({std::make_shared<Image>(noisy), std::make_shared<Image>(truth), nullptr}, p,
                                           null_context()).params;
  DiffusionSchedule s;
  s.scheme = "aos";
  s.lambda0 = *out->get("lambda0");
  s.sigma0_mm = *out->get("sigma0");
  const Image chain = nodes::filter::median3(bias_correct(diffuse(noisy, s, null_context()), sigma));
  CHECK(*out->get("median_scored") == 1);
  CHECK(test::mse(chain, truth) == Approx(*out->get("mse")).epsilon(1e-6));
}

TEST_CASE("when the median cannot beat no filtering, the optimiser scores the diffusion alone", "[optimise]") {
  // One-voxel lines every 8 columns: a 3x3 median erases them, while diffusion along them and between them
  // removes noise.
  Image truth(test::grid_of(40, 40, 1));
  for (std::int64_t j = 0; j < 40; ++j)
    for (std::int64_t i = 0; i < 40; ++i) truth.data[truth.grid.index(i, j, 0)] = i % 8 == 1 ? 200.0f : 100.0f;
  const double sigma = 12;
  auto noisy = std::make_shared<Image>(add_rician_noise(truth, sigma, 33));
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 4;
  p.max_evaluations = 20;
  p.median_threshold = 5;
  RecordingContext ctx;
  const auto out = optimise_parameters_run({noisy, std::make_shared<Image>(truth), nullptr}, p, ctx).params;
  INFO("mse " << *out->get("mse") << " from " << *out->get("mse_start"));
  CHECK(*out->get("median_scored") == 0);
  CHECK(*out->get("improved") == 1);
  bool said = false;
  for (const auto& l : ctx.lines) said |= l.rfind("the chain with its median cannot beat the unfiltered model", 0) == 0;
  CHECK(said);
  // The reported MSE is that of the diffusion alone at the reported parameters.
  DiffusionSchedule s;
  s.scheme = "aos";
  s.lambda0 = *out->get("lambda0");
  s.sigma0_mm = *out->get("sigma0");
  CHECK(test::mse(bias_correct(diffuse(*noisy, s, null_context()), sigma), truth) ==
        Approx(*out->get("mse")).epsilon(1e-6));
}

TEST_CASE("an optimiser that cannot improve on the unfiltered image says so", "[optimise]") {
  // A noise-free image of fine detail: any diffusion only blurs it.
  Image fine(test::grid_of(32, 32, 1));
  for (std::int64_t j = 0; j < 32; ++j)
    for (std::int64_t i = 0; i < 32; ++i) fine.data[fine.grid.index(i, j, 0)] = ((i + j) % 2) ? 200.0f : 100.0f;
  auto img = std::make_shared<Image>(fine);
  OptimiseParametersParams p;
  p.noise_sigma = 1e-3;
  p.grid_points = 3;
  p.max_evaluations = 10;
  RecordingContext ctx;
  const auto out = optimise_parameters_run({img, img, nullptr}, p, ctx).params;
  CHECK(*out->get("improved") == 0);
  bool said = false;
  for (const auto& l : ctx.lines) said |= l.rfind("warning: the optimiser could not improve on the unfiltered image", 0) == 0;
  CHECK(said);
}

TEST_CASE("the optimiser restricts itself to the middle axial slice of a volume", "[optimise]") {
  Image vol = test::class_phantom(12, true, 60, 120, 200);
  for (std::int64_t k = 0; k < 12; ++k) vol.data[vol.grid.index(0, 0, k)] = float(k);
  const Image slice = optimisation_region(vol, "axial_slice", -1, 64);
  CHECK(slice.grid.dims == std::array<std::int64_t, 3>{12, 12, 1});
  CHECK(slice.data[0] == 6.0f);
  CHECK(slice.grid.origin[2] == Approx(6.0));
  const Image cube = optimisation_region(vol, "subvolume", -1, 4);
  CHECK(cube.grid.dims == std::array<std::int64_t, 3>{4, 4, 4});
  CHECK(cube.data[0] == vol.at(4, 4, 4));
}

TEST_CASE("the optimiser needs the noise level", "[optimise][errors]") {
  auto img = std::make_shared<Image>(test::grid_of(8, 8, 1));
  try {
    optimise_parameters_run({img, img, nullptr}, {}, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "noise_sigma is 0; the optimiser needs the noise level");
    CHECK(e.help() == "bind it to the noise estimate, e.g. noise_sigma: {from: sigma.noise, key: sigma}");
  }
}

TEST_CASE("given the real image, the optimiser keeps the median only where SURE says it helps", "[optimise]") {
  // Two "real" images with the same piecewise-constant pseudo ground truth and model: one blocky like the
  // model, where the median cleans what the diffusion leaves, and one with one-voxel lines the median erases.
  Image blocks(test::grid_of(64, 64, 1));
  for (std::int64_t j = 0; j < 64; ++j)
    for (std::int64_t i = 0; i < 64; ++i) blocks.data[blocks.grid.index(i, j, 0)] = 60.0f + 60.0f * (i >= 32) + 80.0f * (j >= 32);
  Image lines = blocks;
  for (std::int64_t j = 0; j < 64; ++j)
    for (std::int64_t i = 1; i < 64; i += 4) lines.data[lines.grid.index(i, j, 0)] += 60.0f;
  const double sigma = 20;
  auto model = std::make_shared<Image>(add_rician_noise(blocks, sigma, 41));
  auto truth = std::make_shared<Image>(blocks);
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 3;
  p.max_evaluations = 10;
  p.median_threshold = 5;
  p.refine_evaluations = 0;  // the decision alone: the returned parameters are the ones it compared
  auto decide = [&](const Image& real, double& mse_median, double& mse_plain) {
    auto image = std::make_shared<Image>(add_rician_noise(real, sigma, 42));
    const auto out = optimise_parameters_run({model, truth, image}, p, null_context()).params;
    DiffusionSchedule s;
    s.scheme = "aos";
    s.lambda0 = *out->get("lambda0");
    s.sigma0_mm = *out->get("sigma0");
    const Image d = bias_correct(diffuse(*image, s, null_context()), sigma);
    mse_median = test::mse(nodes::filter::median3(d), real);
    mse_plain = test::mse(d, real);
    CHECK(out->get("sure_median"));
    return *out->get("median") == 1;
  };
  double with = 0, without = 0;
  CHECK(decide(blocks, with, without));
  INFO("blocks: " << with << " with the median, " << without << " without");
  CHECK(with < without);
  CHECK_FALSE(decide(lines, with, without));
  INFO("lines: " << with << " with the median, " << without << " without");
  CHECK(without < with);
}

TEST_CASE("an image too dark for SURE keeps the median and says why", "[optimise][errors]") {
  const Image truth = test::class_phantom(32, false, 60, 120, 200);
  auto model = std::make_shared<Image>(add_rician_noise(truth, 12, 43));
  Image dark(truth.grid);  // nothing above 3 sigma = 36
  for (std::size_t v = 0; v < dark.data.size(); ++v) dark.data[v] = static_cast<float>(v % 7);
  OptimiseParametersParams p;
  p.noise_sigma = 12;
  p.grid_points = 3;
  p.max_evaluations = 5;
  p.median_threshold = 5;
  RecordingContext ctx;
  const auto out =
      optimise_parameters_run({model, std::make_shared<Image>(truth), std::make_shared<Image>(dark)}, p, ctx).params;
  CHECK(*out->get("median") == 1);
  CHECK_FALSE(out->get("sure_median"));
  bool said = false;
  for (const auto& l : ctx.lines) said |= l.rfind("warning: only 0 voxels of the image exceed 3 sigma (36)", 0) == 0;
  CHECK(said);
}

namespace {

// The chain's true MSE on `real` from `image` with the optimiser's parameters (no median: threshold 0).
double chain_mse(const Scalars& params, const Image& image, const Image& real, double sigma) {
  DiffusionSchedule s;
  s.scheme = "aos";
  s.lambda0 = *params.get("lambda0");
  s.sigma0_mm = *params.get("sigma0");
  return test::mse(diffusion_chain(image, s, sigma, false, null_context()), real);
}

}  // namespace

TEST_CASE("given the real image, SURE refines (lambda0, sigma0) towards the image's own optimum", "[optimise]") {
  // The model knows only the blocks; the real anatomy also has a fine texture the piecewise-constant
  // model lacks, so the model's optimum over-smooths it. Every class is far above 3 sigma: SURE sees all.
  const Image blocks = test::class_phantom(96, false, 80, 140, 200);
  Image real = blocks;
  for (std::int64_t j = 0; j < 96; ++j)
    for (std::int64_t i = 0; i < 96; ++i)
      if (blocks.at(i, j, 0) > 0) real.data[real.grid.index(i, j, 0)] += float(12 * std::sin(1.3 * i) * std::cos(0.9 * j));
  const double sigma = 8;
  auto model = std::make_shared<Image>(add_rician_noise(blocks, sigma, 51));
  auto truth = std::make_shared<Image>(blocks);
  auto image = std::make_shared<Image>(add_rician_noise(real, sigma, 52));
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 4;
  p.max_evaluations = 20;
  p.refine_evaluations = 0;
  const auto from_model = optimise_parameters_run({model, truth, image}, p, null_context()).params;
  CHECK_FALSE(from_model->get("sure_start"));
  p.refine_evaluations = 12;
  RecordingContext ctx;
  const auto refined = optimise_parameters_run({model, truth, image}, p, ctx).params;
  REQUIRE(refined->get("sure_start"));
  CHECK(*refined->get("sure_coverage") > 0.95);
  CHECK(*refined->get("sure_refined") < *refined->get("sure_start"));
  CHECK(*refined->get("mse") == *from_model->get("mse"));  // mse stays the model's
  const double before = chain_mse(*from_model, *image, real, sigma), after = chain_mse(*refined, *image, real, sigma);
  INFO("true MSE " << before << " with the model's optimum, " << after << " refined");
  CHECK(after < 0.97 * before);
  bool said = false;
  for (const auto& l : ctx.lines) said |= l.rfind("refined on the image by SURE over", 0) == 0;
  CHECK(said);
}

TEST_CASE("SURE does not refine when tissue darker than 3 sigma is more than 5% of the object", "[optimise]") {
  const double sigma = 20;  // 3 sigma = 60: the class of 40 is invisible to SURE
  const Image truth = test::class_phantom(64, false, 40, 140, 200);
  auto model = std::make_shared<Image>(add_rician_noise(truth, sigma, 53));
  auto image = std::make_shared<Image>(add_rician_noise(truth, sigma, 54));
  OptimiseParametersParams p;
  p.noise_sigma = sigma;
  p.grid_points = 3;
  p.max_evaluations = 5;
  RecordingContext ctx;
  const auto out = optimise_parameters_run({model, std::make_shared<Image>(truth), image}, p, ctx).params;
  CHECK(*out->get("sure_coverage") < 0.95);
  CHECK_FALSE(out->get("sure_start"));
  bool said = false;
  for (const auto& l : ctx.lines) said |= l.rfind("(lambda0, sigma0) not refined on the image: only ", 0) == 0;
  CHECK(said);
}

TEST_CASE("the real image must share the pseudo ground truth's grid", "[optimise][errors]") {
  auto truth = std::make_shared<Image>(test::class_phantom(16, false, 60, 120, 200));
  auto image = std::make_shared<Image>(test::class_phantom(20, false, 60, 120, 200));
  OptimiseParametersParams p;
  p.noise_sigma = 10;
  p.grid_points = 2;
  p.max_evaluations = 0;
  try {
    optimise_parameters_run({truth, truth, image}, p, null_context());
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "input 'image' (20x20x1 @ 1x1x1 mm) is not on the grid of input 'truth' (16x16x1 @ 1x1x1 mm): the dims differ");
    CHECK(e.help() == "resample input 'image' onto the grid of input 'truth', or connect inputs that share one grid");
  }
}

TEST_CASE("the optimiser's search diffuses with its schedule params at the searched point", "[optimise]") {
  OptimiseParametersParams p;
  p.noise_sigma = 10;
  p.scheme = "explicit";
  p.m = 4;
  p.beta_mm2 = 10;
  p.max_iterations = 7;
  const Image img = test::class_phantom(8, false, 60, 120, 200);
  const ModelSearch search(img, img, p, null_context());
  const DiffusionSchedule s = search.schedule_at({std::log(0.5), 1.5});
  CHECK(s.lambda0 == Approx(5.0));
  CHECK(s.sigma0_mm == 1.5);
  CHECK(s.scheme == "explicit");
  CHECK(s.m == 4);
  CHECK(s.beta_mm2 == 10);
  CHECK(s.max_iterations == 7);
  CHECK(search.lower == std::vector<double>{std::log(0.03), 0.0});
  CHECK(search.upper == std::vector<double>{std::log(3.0), 4.0});
}

TEST_CASE("the optimiser and the diffusion node declare the same schedule params", "[optimise]") {
  const NodeType ad = anisotropic_diffusion_node(), opt = optimise_parameters_node();
  std::vector<std::string> names;
  for (const ParamSpec& a : ad.params) {
    if (a.name == "lambda0" || a.name == "sigma0_mm") continue;  // what the optimiser searches
    names.push_back(a.name);
    const auto o = std::find_if(opt.params.begin(), opt.params.end(), [&](const ParamSpec& q) { return q.name == a.name; });
    REQUIRE(o != opt.params.end());
    INFO(a.name);
    CHECK(o->default_value == a.default_value);
    CHECK(o->unit == a.unit);
    CHECK(o->range.min == a.range.min);
    CHECK(o->range.max == a.range.max);
    CHECK(o->choices == a.choices);
    CHECK(o->doc == a.doc);
  }
  CHECK(names == std::vector<std::string>{"alpha_mm2", "beta_mm2", "m", "scheme", "dt_mm2", "max_time_mm2",
                                          "max_iterations", "tolerance"});
}
