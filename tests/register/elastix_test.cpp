#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "framework/error.h"
#include "nodes/image/phantom.h"
#include "nodes/io/elastix_parameters.h"
#include "nodes/register/elastix.h"
#include "nodes/register/elastix_process.h"

using namespace mf;
using namespace mf::nodes;
namespace fs = std::filesystem;

namespace {

bool have_elastix() { return fs::exists("/usr/bin/elastix"); }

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

double mean_abs_difference(const Image& a, const Image& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) s += std::abs(a.data[i] - b.data[i]);
  return s / static_cast<double>(a.data.size());
}

// Our leftovers in the temporary folder.
int temp_folders() {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    if (e.path().filename().string().rfind("mf_elastix_", 0) == 0) ++n;
  return n;
}

registration::ElastixParams quick() {
  registration::ElastixParams p;
  p.resolutions = 2;
  p.affine_iterations = 100;
  p.bspline_iterations = 200;
  p.samples = 2000;
  p.grid_spacing_mm = 24;
  p.threads = 1;
  return p;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return std::string(e.what()) + "\nhelp: " + e.help();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("register.elastix recovers a known field on a phantom and leaves nothing in the temporary folder") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/elastix is absent (Debian package elastix)");
    return;
  }
  const Pair pair = known_field_pair();
  const int before_folders = temp_folders();
  const auto p = quick();
  const auto out = registration::elastix_run({pair.fixed, pair.moving, nullptr, nullptr}, p, null_context());
  CHECK(temp_folders() == before_folders);
  REQUIRE(out.transform->elements.size() == 2);  // elastix's order: the affine first, then the B-spline
  CHECK(out.transform->elements[0].kind == TransformElement::Kind::Affine);
  CHECK(out.transform->elements[1].kind == TransformElement::Kind::BSpline);
  const double before = mean_field_error(pair, Transform()), after = mean_field_error(pair, *out.transform);
  INFO("field error " << before << " -> " << after << " mm");
  CHECK(after < 0.8 * before);  // 2.45 -> 1.79 mm (register.ffd_level: -> 1.69); the phantom's flat parts hold no field
  CHECK(mean_abs_difference(*out.warped, *pair.fixed) < 0.3 * mean_abs_difference(*pair.moving, *pair.fixed));
  CHECK(out.warped->grid.same_geometry(pair.fixed->grid));
  // Adaptive stochastic gradient descent runs every iteration it is given.
  CHECK(out.stats->get("affine_iterations").value() == 2 * p.affine_iterations);
  CHECK(out.stats->get("iterations").value() == 2 * (p.affine_iterations + p.bspline_iterations));
  CHECK(out.stats->get("metric_final").value() < out.stats->get("affine_metric_final").value());
  // Fixed seed, same result.
  const auto again = registration::elastix_run({pair.fixed, pair.moving, nullptr, nullptr}, p, null_context());
  CHECK(again.transform->digest() == out.transform->digest());
}

TEST_CASE("register.elastix runs one stage with a fixed mask and mutual information, and composes onto an incoming transform") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/elastix is absent (Debian package elastix)");
    return;
  }
  const Pair pair = known_field_pair();
  auto mask = std::make_shared<Image>(pair.fixed->grid);
  for (std::size_t i = 0; i < mask->data.size(); ++i) mask->data[i] = pair.fixed->data[i] > 0.05f ? 1.0f : 0.0f;
  auto p = quick();
  p.stages = "affine";
  p.metric = "mi";
  const auto out = registration::elastix_run({pair.fixed, pair.moving, nullptr, mask}, p, null_context());
  REQUIRE(out.transform->elements.size() == 1);
  CHECK(out.transform->elements[0].kind == TransformElement::Kind::Affine);
  CHECK(out.stats->get("bspline_iterations") == std::nullopt);
  CHECK(out.stats->get("metric_final").value() < 0);  // Mattes MI is reported negated
  // That affine as the incoming transform of a B-spline stage (elastix's -t0): kept exactly, composed before.
  auto q = quick();
  q.stages = "bspline";
  const auto both = registration::elastix_run({pair.fixed, pair.moving, out.transform, nullptr}, q, null_context());
  REQUIRE(both.transform->elements.size() == 2);
  CHECK(both.transform->elements[0].matrix == out.transform->elements[0].matrix);
  CHECK(both.transform->elements[1].kind == TransformElement::Kind::BSpline);
  CHECK(mean_field_error(pair, *both.transform) < mean_field_error(pair, *out.transform));
}

TEST_CASE("a cancelled run stops elastix and removes its temporary folder") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/elastix is absent (Debian package elastix)");
    return;
  }
  struct CancelSoon final : Context {
    mutable int polls = 0;
    bool cancelled() const override { return ++polls > 2; }
  } ctx;
  const Pair pair = known_field_pair();
  const int before_folders = temp_folders();
  CHECK_THROWS_AS(registration::elastix_run({pair.fixed, pair.moving, nullptr, nullptr}, registration::ElastixParams{}, ctx),
                  Cancelled);
  CHECK(ctx.polls == 3);
  CHECK(temp_folders() == before_folders);
}

TEST_CASE("register.elastix refuses what elastix cannot register, and names the package when it is missing") {
  const Pair pair = known_field_pair();
  CHECK(message_of([] { registration::find_elastix_executable("no_such_elastix_here"); }) ==
        "the no_such_elastix_here executable is not installed (register.elastix runs it)\n"
        "help: install the Debian package elastix (apt-get install elastix), or register with register.affine and "
        "register.ffd_level");
  auto flat = std::make_shared<Image>(*pair.fixed);
  flat->grid.dims = {32, 32 * 32, 1};
  CHECK(message_of([&] { registration::elastix_run({flat, pair.moving, nullptr, nullptr}, quick(), null_context()); })
            .find("register.elastix registers 3D images; an input is 32x1024x1") == 0);
  auto empty = std::make_shared<Image>(pair.fixed->grid);
  CHECK(message_of([&] { registration::elastix_run({pair.fixed, pair.moving, nullptr, empty}, quick(), null_context()); })
            .find("the fixed mask is empty") == 0);
}

TEST_CASE("register.elastix writes the peer's parameter files from its params") {
  registration::ElastixParams p;
  const std::string affine = registration::elastix_parameter_text("affine", true, p);
  const std::string bspline = registration::elastix_parameter_text("bspline", false, p);
  const auto a = io::ElastixParameters::parse(affine, "affine.txt");
  const auto b = io::ElastixParameters::parse(bspline, "bspline.txt");
  CHECK(a.text("Transform") == "AffineTransform");
  CHECK(a.text("Metric") == "AdvancedMeanSquares");
  CHECK(a.text("AutomaticTransformInitializationMethod") == "CenterOfGravity");
  CHECK(a.numbers("MaximumNumberOfIterations", 1) == std::vector<double>{300});
  CHECK(b.text("Transform") == "BSplineTransform");
  CHECK(b.numbers("FinalGridSpacingInVoxels", 3) == std::vector<double>{12, 12, 12});
  CHECK(b.numbers("GridSpacingSchedule", 4) == std::vector<double>{8, 4, 2, 1});
  CHECK(b.numbers("MaximumNumberOfIterations", 1) == std::vector<double>{500});
  CHECK_FALSE(b.has("AutomaticTransformInitialization"));
  p.metric = "mi";
  p.grid_spacing_mm = 20;
  p.resolutions = 3;
  const auto c = io::ElastixParameters::parse(registration::elastix_parameter_text("bspline", true, p), "c.txt");
  CHECK(c.text("Metric") == "AdvancedMattesMutualInformation");
  CHECK(c.numbers("FinalGridSpacingInPhysicalUnits", 3) == std::vector<double>{20, 20, 20});
  CHECK_FALSE(c.has("FinalGridSpacingInVoxels"));
  CHECK(c.numbers("GridSpacingSchedule", 3) == std::vector<double>{4, 2, 1});
}
