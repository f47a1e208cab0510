#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <random>

#include "framework/error.h"
#include "io_test_util.h"
#include "nodes/io/elastix_parameters.h"
#include "nodes/io/elastix_transform.h"
#include "nodes/io/metaimage.h"
#include "nodes/types/transform.h"

using namespace mf;
using namespace mf::nodes::io;
using mf::test::TempDir;
using Point = std::array<double, 3>;
namespace fs = std::filesystem;

namespace {

Grid oblique_grid(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing) {
  Grid g;
  g.dims = dims;
  g.spacing = spacing;
  g.origin = {-12.5, 7.0, 3.25};
  const double c = std::cos(0.2), s = std::sin(0.2);  // rotated about z
  g.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  return g;
}

std::shared_ptr<BSplineField> random_ffd(const Grid& lattice, double amplitude_mm, unsigned seed) {
  auto b = std::make_shared<BSplineField>(lattice);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude_mm, amplitude_mm);
  for (auto& c : b->coefficients) c = u(rng);
  return b;
}

std::array<double, 16> some_affine() {
  return {1.02, 0.03, -0.01, 2.5, -0.02, 0.98, 0.04, -1.25, 0.01, -0.03, 1.01, 0.75, 0, 0, 0, 1};
}

// Points over and around `g` (half its extent beyond each face).
std::vector<Point> sample_points(const Grid& g, unsigned seed, int n = 400) {
  std::mt19937 rng(seed);
  std::vector<Point> out;
  for (int i = 0; i < n; ++i) {
    Point ijk;
    for (int a = 0; a < 3; ++a) {
      std::uniform_real_distribution<double> u(-0.5 * static_cast<double>(g.dims[a]), 1.5 * static_cast<double>(g.dims[a]));
      ijk[a] = g.dims[a] == 1 ? 0.0 : u(rng);
    }
    out.push_back(g.to_world(ijk));
  }
  return out;
}

double max_difference(const Transform& a, const Transform& b, const std::vector<Point>& points) {
  double worst = 0;
  for (const auto& p : points) {
    const auto x = a.apply(p), y = b.apply(p);
    for (int r = 0; r < 3; ++r) worst = std::max(worst, std::abs(x[r] - y[r]));
  }
  return worst;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return std::string(e.what()) + "\nhelp: " + e.help();
  }
  return "(no error)";
}

// A registration-like chain: a fine and a coarse lattice in fixed space, then an affine (ours: [ffd2, ffd1, affine]).
Transform our_chain(const Grid& image) {
  Transform t;
  t.elements.push_back(TransformElement::ffd(random_ffd(covering_lattice(image, 8.0), 1.0, 3)));
  t.elements.push_back(TransformElement::ffd(random_ffd(covering_lattice(image, 16.0), 2.0, 4)));
  t.elements.push_back(TransformElement::affine(some_affine()));
  return t;
}

}  // namespace

TEST_CASE("an elastix chain written by us reads back as the same transform, one file per element") {
  TempDir dir;
  const Grid image = oblique_grid({20, 18, 12}, {1.5, 1.2, 2.0});
  Transform t = our_chain(image);
  auto field = std::make_shared<Field>(oblique_grid({6, 5, 4}, {3, 3, 3}));
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  for (auto& v : field->data) v = u(rng);
  t.elements.push_back(TransformElement::displacement(field));
  write_elastix_transform(t, dir / "out.txt", &image);
  CHECK(dir.files() == std::vector<std::string>{"out.0.txt", "out.1.txt", "out.2.txt", "out.field.mha", "out.txt"});
  const auto back = read_elastix_transform(dir / "out.txt");
  REQUIRE(back->elements.size() == 4);
  CHECK(back->elements[0].kind == TransformElement::Kind::BSpline);
  CHECK(back->elements[2].kind == TransformElement::Kind::Affine);
  CHECK(back->elements[2].matrix == t.elements[2].matrix);  // shortest round-trip numbers: exact
  CHECK(back->elements[3].field->data == field->data);
  CHECK(back->elements[3].field->grid.same_geometry(field->grid, 1e-12));
  CHECK(max_difference(t, *back, sample_points(image, 1)) < 1e-9);
  // The padding is added once: writing what was read gives the same lattices.
  write_elastix_transform(*back, dir / "again.txt", &image);
  const auto again = read_elastix_transform(dir / "again.txt");
  CHECK(again->elements[0].bspline->lattice.dims == back->elements[0].bspline->lattice.dims);
  CHECK(again->elements[0].bspline->coefficients == back->elements[0].bspline->coefficients);
  // The chain names its files by absolute path, but still reads when its folder is moved.
  const auto moved = dir.path() / "moved";
  fs::create_directory(moved);
  for (const char* f : {"out.0.txt", "out.1.txt", "out.2.txt", "out.txt", "out.field.mha"}) fs::rename(dir / f, moved / f);
  CHECK(max_difference(t, *read_elastix_transform(moved / "out.txt"), sample_points(image, 2)) < 1e-9);
}

TEST_CASE("an elastix transform is readable and writable through the registry as .txt") {
  TempDir dir;
  const auto& registry = mf::test::io_registry();
  const auto* writer = registry.writer_for(Transform::kTypeName, dir / "t.txt");
  const auto* reader = registry.reader_for(Transform::kTypeName, dir / "t.txt");
  REQUIRE(writer);
  REQUIRE(reader);
  const Transform t = *Transform::affine(some_affine());
  mf::test::CaptureLog log;
  writer->write(t, dir / "t.txt", log);
  CHECK(log.text().find("warning: '" + (dir / "t.txt").string() + "': an affine transform has no grid of its own") == 0);
  const auto back = std::dynamic_pointer_cast<const Transform>(reader->read(dir / "t.txt", {}));
  REQUIRE(back);
  CHECK(back->elements.at(0).matrix == t.elements[0].matrix);
  CHECK(message_of([&] { reader->read(dir / "t.txt", {{"scale", "2"}}); }).find("the units and scale options do not apply") !=
        std::string::npos);
  // A file without a known extension is recognised by its "(Transform " line.
  fs::copy_file(dir / "t.txt", dir / "annexed");
  CHECK(registry.reader_for(Transform::kTypeName, dir / "annexed") == reader);
}

TEST_CASE("without a reference grid the written output grid is the first lattice's region in fixed space") {
  const Grid image = oblique_grid({20, 18, 12}, {1.5, 1.2, 2.0});
  const Transform ours = our_chain(image);
  const auto g = elastix_reference_grid(ours);
  REQUIRE(g);
  CHECK(g->origin[0] == Approx(image.origin[0]).margin(1e-9));
  const auto far = g->to_world({double(g->dims[0] - 1), double(g->dims[1] - 1), double(g->dims[2] - 1)});
  const auto image_far = image.to_world({19, 17, 11});
  for (int a = 0; a < 3; ++a) CHECK(far[a] == Approx(image_far[a]).margin(1e-9));
  // elastix's order: an affine first, then a lattice in the space after it: the region is pulled back.
  Transform elastix_order;
  elastix_order.elements.push_back(TransformElement::affine(some_affine()));
  elastix_order.elements.push_back(ours.elements[0]);
  const auto back = elastix_reference_grid(elastix_order);
  REQUIRE(back);
  const auto mapped = elastix_order.elements[0];
  const Transform affine_only = *Transform::affine(mapped.matrix);
  const auto corner = affine_only.apply(back->origin);
  for (int a = 0; a < 3; ++a) CHECK(corner[a] == Approx(g->origin[a]).margin(1e-9));
  CHECK_FALSE(elastix_reference_grid(affine_only));
}

TEST_CASE("a transform's domain (the fixed grid it was estimated on) is the output grid written, and read back") {
  TempDir dir;
  const Grid image = oblique_grid({20, 18, 12}, {1.5, 1.2, 2.0});
  Transform t = our_chain(image);
  t.domain = image;
  write_elastix_transform(t, dir / "t.txt");
  const auto back = read_elastix_transform(dir / "t.txt");
  REQUIRE(back->domain);
  CHECK(back->domain->same_geometry(image, 1e-9));
}

TEST_CASE("a planar chain is written as a 2D elastix file and reads back the same") {
  TempDir dir;
  Grid image;
  image.dims = {24, 20, 1};
  image.spacing = {1.0, 1.5, 1.0};
  image.origin = {4, -3, 0};
  Transform t;
  t.elements.push_back(TransformElement::ffd(random_ffd(covering_lattice(image, 6.0), 1.0, 5)));
  auto& c = std::const_pointer_cast<BSplineField>(t.elements[0].bspline)->coefficients;
  for (std::size_t v = 2; v < c.size(); v += 3) c[v] = 0;
  t.elements.push_back(TransformElement::affine({0.98, 0.1, 0, 1.5, -0.1, 1.01, 0, -2, 0, 0, 1, 0, 0, 0, 0, 1}));
  write_elastix_transform(t, dir / "flat.txt", &image);
  const auto p = ElastixParameters::read(dir / "flat.txt");
  CHECK(p.text("FixedImageDimension") == "2");
  CHECK(p.numbers("TransformParameters", 6).size() == 6);
  CHECK(max_difference(t, *read_elastix_transform(dir / "flat.txt"), sample_points(image, 3)) < 1e-9);
}

TEST_CASE("elastix transform files are checked before anything is built, and errors say where and how to fix") {
  TempDir dir;
  const std::string head = "(FixedImageDimension 3)\n(MovingImageDimension 3)\n(HowToCombineTransforms \"Compose\")\n";
  const auto at = [&](const std::string& name, const std::string& text) {
    mf::test::write_text(dir / name, text);
    return message_of([&] { read_elastix_transform(dir / name); });
  };
  const std::string affine = "(Transform \"AffineTransform\")\n(NumberOfParameters 12)\n"
                             "(TransformParameters 1 0 0 0 1 0 0 0 1 0 0 0)\n(CenterOfRotationPoint 0 0 0)\n";
  CHECK(at("kind.txt", head + "(Transform \"SplineKernelTransform\")\n(NumberOfParameters 0)\n") ==
        (dir / "kind.txt").string() + ":4: (Transform ...) \"SplineKernelTransform\" is a transform kind morphflow does not read\n"
        "help: morphflow reads AffineTransform, EulerTransform, SimilarityTransform, TranslationTransform, BSplineTransform, "
        "RecursiveBSplineTransform, DeformationFieldTransform; rerun elastix with one of them");
  CHECK(at("count.txt", head + "(Transform \"AffineTransform\")\n(NumberOfParameters 11)\n(TransformParameters 1 0 0 0 1 0 0 0 1 0 0)\n") ==
        (dir / "count.txt").string() + ":5: (NumberOfParameters ...) = 11, but a 3D AffineTransform has 12\n"
        "help: the file is damaged or was edited: take the TransformParameters file elastix wrote");
  CHECK(at("missing.txt", "(Transform \"AffineTransform\")\n(NumberOfParameters 12)\n") ==
        "'" + (dir / "missing.txt").string() + "': (FixedImageDimension ...) is missing\n"
        "help: a TransformParameters file that elastix wrote has it; add (FixedImageDimension ...)");
  const std::string grid = head + "(Transform \"BSplineTransform\")\n(GridSize 4 4 4)\n(GridSpacing 5 5 5)\n(GridOrigin 0 0 0)\n";
  CHECK(at("grid.txt", grid + "(NumberOfParameters 191)\n(TransformParameters 0)\n").find(
            ":8: (NumberOfParameters ...) = 191, but a 3D BSplineTransform on this GridSize has 192") != std::string::npos);
  CHECK(at("values.txt", grid + "(NumberOfParameters 192)\n(TransformParameters 0 0)\n").find(
            ":9: (TransformParameters ...) has 2 values, but NumberOfParameters is 192") != std::string::npos);
  CHECK(at("small.txt", head + "(Transform \"BSplineTransform\")\n(NumberOfParameters 0)\n(GridSize 3 4 4)\n").find(
            "(GridSize ...) has 3 control points on axis 0") != std::string::npos);
  CHECK(at("add.txt", "(HowToCombineTransforms \"Add\")\n(FixedImageDimension 3)\n" + affine) ==
        (dir / "add.txt").string() + ":1: (HowToCombineTransforms ...) \"Add\" (T_initial(x) + T_current(x) - x) is not a chain "
        "morphflow can hold\nhelp: rerun elastix with (HowToCombineTransforms \"Compose\"), its default");
  CHECK(at("line.txt", head + "Transform AffineTransform\n").find(":4: not an elastix parameter line") != std::string::npos);
  CHECK(at("twice.txt", head + affine + "(NumberOfParameters 12)\n").find(":8: (NumberOfParameters ...) is given twice") !=
        std::string::npos);
  CHECK(at("nn.txt", head + "(Transform \"DeformationFieldTransform\")\n(NumberOfParameters 0)\n(DeformationFieldFileName \"f.mha\")\n")
            .find("(DeformationFieldInterpolationOrder ...) is 0 (nearest neighbour)") != std::string::npos);
  // Chains: a missing initial file, a loop, a mixed dimension.
  CHECK(at("lost.txt", head + affine + "(InitialTransformParametersFileName \"gone/nowhere.txt\")\n")
            .find("(InitialTransformParametersFileName ...) names \"gone/nowhere.txt\", which is not there") != std::string::npos);
  mf::test::write_text(dir / "a.txt", head + affine + "(InitialTransformParametersFileName \"b.txt\")\n");
  CHECK(at("b.txt", head + affine + "(InitialTransformParametersFileName \"a.txt\")\n") ==
        (dir / "a.txt").string() + ":8: (InitialTransformParametersFileName ...) leads back to '" + (dir / "b.txt").string() +
        "': the chain loops\nhelp: end the chain with (InitialTransformParametersFileName \"NoInitialTransform\")");
  for (int i = 0; i <= kMaxElastixChain; ++i)
    mf::test::write_text(dir / ("d" + std::to_string(i) + ".txt"),
                         head + affine + "(InitialTransformParametersFileName \"d" + std::to_string(i + 1) + ".txt\")\n");
  CHECK(message_of([&] { read_elastix_transform(dir / "d0.txt"); })
            .find("continues a chain of more than 64 transforms") != std::string::npos);
}

TEST_CASE("elastix's linear kinds and 2D files are read with their centre of rotation") {
  TempDir dir;
  // Translation: exactly a shift (LPS -> RAS flips x and y).
  mf::test::write_text(dir / "t.txt", "(Transform \"TranslationTransform\")\n(NumberOfParameters 3)\n(TransformParameters 1 2 3)\n"
                                      "(FixedImageDimension 3)\n");
  CHECK(read_elastix_transform(dir / "t.txt")->apply({0, 0, 0}) == Point{-1, -2, 3});
  // A 2D Euler rotation of 90 degrees about the LPS point (1, 0): the centre maps to itself, z is untouched.
  mf::test::write_text(dir / "e.txt", "(Transform \"EulerTransform\")\n(NumberOfParameters 3)\n"
                                      "(TransformParameters 1.5707963267948966 0 0)\n(CenterOfRotationPoint 1 0)\n(FixedImageDimension 2)\n");
  const auto e = read_elastix_transform(dir / "e.txt");
  const auto c = e->apply({-1, 0, 7});
  CHECK(c[0] == Approx(-1).margin(1e-12));
  CHECK(c[1] == Approx(0).margin(1e-12));
  CHECK(c[2] == 7);
  const auto q = e->apply({-2, 0, 0});  // LPS (2, 0) -> (1, 1) in LPS -> RAS (-1, -1)
  CHECK(q[0] == Approx(-1).margin(1e-12));
  CHECK(q[1] == Approx(-1).margin(1e-12));
  // Similarity (not in Debian's elastix build, so checked by hand): versor (0, 0, sin 45deg) is +90 deg
  // about z (x -> y), then scale 2, then the translation (1, 0, 0); all LPS.
  mf::test::write_text(dir / "s.txt", "(Transform \"SimilarityTransform\")\n(NumberOfParameters 7)\n"
                                      "(TransformParameters 0 0 0.70710678118654757 1 0 0 2)\n(FixedImageDimension 3)\n");
  const auto s = read_elastix_transform(dir / "s.txt")->apply({-1, 0, 0});  // LPS (1, 0, 0) -> (1, 2, 0)
  CHECK(s[0] == Approx(-1).margin(1e-12));
  CHECK(s[1] == Approx(-2).margin(1e-12));
  CHECK(s[2] == Approx(0).margin(1e-12));
  // 2D similarity: scale, angle, translation.
  mf::test::write_text(dir / "s2.txt", "(Transform \"SimilarityTransform\")\n(NumberOfParameters 4)\n"
                                       "(TransformParameters 3 1.5707963267948966 0 1)\n(FixedImageDimension 2)\n");
  const auto s2 = read_elastix_transform(dir / "s2.txt")->apply({-1, 0, 0});  // LPS (1, 0) -> (0, 3) + (0, 1)
  CHECK(s2[0] == Approx(0).margin(1e-12));
  CHECK(s2[1] == Approx(-4).margin(1e-12));
}

// ---- against elastix itself (Debian package `elastix`)

namespace {

bool have_elastix() { return fs::exists("/usr/bin/elastix") && fs::exists("/usr/bin/transformix"); }

int run(const std::string& command, const fs::path& log) {
  return std::system((command + " > '" + log.string() + "' 2>&1").c_str());
}

Image blob_image(const Grid& g, Point centre) {
  Image img(g);
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i) {
        const auto x = g.to_world({double(i), double(j), double(k)});
        const double r1 = std::pow(x[0] - centre[0], 2) / 40 + std::pow(x[1] - centre[1], 2) / 25 + std::pow(x[2] - centre[2], 2) / 30;
        const double r2 = std::pow(x[0] - centre[0] - 6, 2) / 10 + std::pow(x[1] - centre[1] + 4, 2) / 12 + std::pow(x[2] - centre[2], 2) / 9;
        img.data[g.index(i, j, k)] = static_cast<float>(100 * std::exp(-r1) + 60 * std::exp(-r2));
      }
  return img;
}

void write_image(const Image& img, const fs::path& path) { write_metaimage({img.grid, 1, img.data}, path); }

// transformix -def all on `tp`: the displacement field, read into RAS.
Field transformix_field(const fs::path& tp, const fs::path& out) {
  fs::create_directories(out);
  const int rc = run("transformix -tp '" + tp.string() + "' -def all -out '" + out.string() + "' -threads 1", out / "stdout.txt");
  INFO(mf::test::read_text(out / "stdout.txt").substr(0, 3000));
  REQUIRE(rc == 0);
  REQUIRE(fs::exists(out / "deformationField.mha"));
  Volume v = read_metaimage(out / "deformationField.mha");
  REQUIRE(v.components == 3);
  Field f(v.grid);
  for (std::size_t i = 0; i < v.data.size(); ++i) f.data[i] = (i % 3 < 2 ? -1.0f : 1.0f) * v.data[i];
  return f;
}

double max_field_difference(const Field& a, const Field& b) {
  REQUIRE(a.grid.same_geometry(b.grid, 1e-6));
  double worst = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) worst = std::max(worst, double(std::abs(a.data[i] - b.data[i])));
  return worst;
}

double max_abs(const Field& f) {
  double m = 0;
  for (float v : f.data) m = std::max(m, double(std::abs(v)));
  return m;
}

std::string elastix_params(const std::string& transform, const std::string& extra) {
  return "(FixedInternalImagePixelType \"float\")\n(MovingInternalImagePixelType \"float\")\n(UseDirectionCosines \"true\")\n"
         "(Registration \"MultiResolutionRegistration\")\n(Interpolator \"BSplineInterpolator\")\n"
         "(ResampleInterpolator \"FinalBSplineInterpolator\")\n(Resampler \"DefaultResampler\")\n"
         "(FixedImagePyramid \"FixedSmoothingImagePyramid\")\n(MovingImagePyramid \"MovingSmoothingImagePyramid\")\n"
         "(Optimizer \"AdaptiveStochasticGradientDescent\")\n(Transform \"" + transform + "\")\n"
         "(Metric \"AdvancedMeanSquares\")\n(AutomaticScalesEstimation \"true\")\n(HowToCombineTransforms \"Compose\")\n"
         "(NumberOfResolutions 1)\n(MaximumNumberOfIterations 40)\n(NumberOfSpatialSamples 2000)\n"
         "(NewSamplesEveryIteration \"true\")\n(ImageSampler \"RandomCoordinate\")\n(BSplineInterpolationOrder 1)\n"
         "(FinalBSplineInterpolationOrder 3)\n(DefaultPixelValue 0)\n(WriteResultImage \"false\")\n(ResultImageFormat \"mha\")\n" + extra;
}

// elastix's run of `stages` (transform kinds, each its own parameter file) on a rotated, shifted blob pair.
fs::path run_elastix(const TempDir& dir, const std::vector<std::string>& stages, Grid& fixed_grid) {
  fixed_grid = oblique_grid({22, 20, 14}, {1.5, 1.2, 2.0});
  write_image(blob_image(fixed_grid, fixed_grid.to_world({11, 10, 7})), dir / "fixed.mha");
  const auto mc = fixed_grid.to_world({11.8, 9.4, 7.5});
  write_image(blob_image(fixed_grid, mc), dir / "moving.mha");
  std::string args;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string extra = stages[i].find("BSpline") != std::string::npos ? "(FinalGridSpacingInVoxels 5 5 5)\n"
                              : i == 0                        ? "(AutomaticTransformInitialization \"true\")\n"
                                                                : "";
    const auto p = dir / ("p" + std::to_string(i) + ".txt");
    mf::test::write_text(p, elastix_params(stages[i], extra));
    args += " -p '" + p.string() + "'";
  }
  fs::create_directories(dir / "elx");
  const int rc = run("elastix -f '" + (dir / "fixed.mha").string() + "' -m '" + (dir / "moving.mha").string() + "'" + args +
                         " -out '" + (dir / "elx").string() + "' -threads 1",
                     dir / "elastix_stdout.txt");
  INFO(mf::test::read_text(dir / "elastix_stdout.txt").substr(0, 2000));
  REQUIRE(rc == 0);
  return dir / "elx" / ("TransformParameters." + std::to_string(stages.size() - 1) + ".txt");
}

}  // namespace

TEST_CASE("files elastix wrote read into transforms that match transformix's field, and written back they still do") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/elastix is absent (Debian package elastix)");
    return;
  }
  const std::vector<std::vector<std::string>> runs = {{"AffineTransform", "BSplineTransform"},
                                                      {"EulerTransform", "RecursiveBSplineTransform"},
                                                      {"TranslationTransform"}};
  for (const auto& stages : runs) {
    DYNAMIC_SECTION(stages.front() << (stages.size() > 1 ? " + " + stages.back() : std::string())) {
      TempDir dir;
      Grid fixed;
      const fs::path tp = run_elastix(dir, stages, fixed);
      const Field theirs = transformix_field(tp, dir / "tfx");
      REQUIRE(theirs.grid.same_geometry(fixed, 1e-5));
      CHECK(max_abs(theirs) > 0.3);  // the registration moved something
      const auto ours = read_elastix_transform(tp);
      CHECK(ours->elements.size() == stages.size());
      CHECK(max_field_difference(*ours->to_field(fixed), theirs) < 1e-3);
      // Read then written (with and without the fixed grid): transformix gives the same field.
      write_elastix_transform(*ours, dir / "ours" / "t.txt", &fixed);
      CHECK(max_field_difference(transformix_field(dir / "ours" / "t.txt", dir / "tfx2"), theirs) < 1e-3);
    }
  }
}

TEST_CASE("transformix evaluates a chain we wrote as we do: fixed-space lattices first, an affine, a dense field") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/transformix is absent (Debian package elastix)");
    return;
  }
  TempDir dir;
  const Grid image = oblique_grid({20, 18, 12}, {1.5, 1.2, 2.0});
  Transform t = our_chain(image);
  // A dense field beyond the image that is zero in its outer layers: within half a voxel outside its grid
  // ITK extends the border value where our element fades to zero, so the border must not matter.
  Grid fg = image;
  for (auto& d : fg.dims) d += 6;
  fg.origin = image.to_world({-3, -3, -3});
  auto field = std::make_shared<Field>(fg);
  for (std::int64_t k = 2; k < fg.dims[2] - 2; ++k)
    for (std::int64_t j = 2; j < fg.dims[1] - 2; ++j)
      for (std::int64_t i = 2; i < fg.dims[0] - 2; ++i)
        for (int c = 0; c < 3; ++c)
          field->data[3 * fg.index(i, j, k) + c] = static_cast<float>(0.8 * std::sin(0.3 * double(i + 2 * j + 3 * k) + c));
  t.elements.insert(t.elements.begin() + 1, TransformElement::displacement(field));
  write_elastix_transform(t, dir / "chain.txt", &image);
  const Field theirs = transformix_field(dir / "chain.txt", dir / "tfx");
  CHECK(max_abs(theirs) > 1.0);
  CHECK(max_field_difference(*t.to_field(image), theirs) < 1e-3);
  // Without a reference the output grid is the first lattice's interior, at a quarter of its spacing.
  const Transform lattices_then_affine = our_chain(image);
  write_elastix_transform(lattices_then_affine, dir / "nogrid.txt");
  const Field on_own_grid = transformix_field(dir / "nogrid.txt", dir / "tfx2");
  CHECK(on_own_grid.grid.same_geometry(*elastix_reference_grid(lattices_then_affine), 1e-6));
  CHECK(max_field_difference(*lattices_then_affine.to_field(on_own_grid.grid), on_own_grid) < 1e-3);
}

namespace {

// A 2D MetaImage written by hand (our writer always writes 3D), ITK geometry (LPS).
void write_2d_mha(const fs::path& path, int nx, int ny, const std::function<float(double, double)>& value_at_lps) {
  const double sx = 1.2, sy = 1.5, ox = 3, oy = -2, c = std::cos(0.15), s = std::sin(0.15);
  std::string header = "ObjectType = Image\nNDims = 2\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                       "CompressedData = False\nTransformMatrix = " + elastix_number(c) + " " + elastix_number(s) + " " +
                       elastix_number(-s) + " " + elastix_number(c) + "\nOffset = 3 -2\nElementSpacing = 1.2 1.5\n"
                       "DimSize = " + std::to_string(nx) + " " + std::to_string(ny) + "\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
  std::vector<float> data;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) data.push_back(value_at_lps(ox + c * sx * i - s * sy * j, oy + s * sx * i + c * sy * j));
  mf::test::write_text(path, header + mf::test::bytes_of(data));
}

}  // namespace

TEST_CASE("2D files elastix wrote read as transforms that leave z alone and match transformix's 2D field") {
  if (!have_elastix()) {
    WARN("skipped: /usr/bin/elastix is absent (Debian package elastix)");
    return;
  }
  TempDir dir;
  const auto blob = [](double cx, double cy) {
    return [cx, cy](double x, double y) {
      return float(100 * std::exp(-((x - cx) * (x - cx) / 30 + (y - cy) * (y - cy) / 20)) +
                   60 * std::exp(-((x - cx - 5) * (x - cx - 5) / 8 + (y - cy + 3) * (y - cy + 3) / 8)));
    };
  };
  write_2d_mha(dir / "fixed.mha", 30, 26, blob(18, 16));
  write_2d_mha(dir / "moving.mha", 30, 26, blob(19.5, 15));
  std::string args;
  for (const char* stage : {"AffineTransform", "BSplineTransform"}) {
    const auto p = dir / (std::string(stage) + ".txt");
    std::string text = elastix_params(stage, std::string(stage) == "AffineTransform" ? "" : "(FinalGridSpacingInVoxels 6 6)\n");
    text.replace(0, 0, "(FixedImageDimension 2)\n(MovingImageDimension 2)\n");
    mf::test::write_text(p, text);
    args += " -p '" + p.string() + "'";
  }
  fs::create_directories(dir / "elx");
  REQUIRE(run("elastix -f '" + (dir / "fixed.mha").string() + "' -m '" + (dir / "moving.mha").string() + "'" + args + " -out '" +
                  (dir / "elx").string() + "' -threads 1",
              dir / "elastix_stdout.txt") == 0);
  const fs::path tp = dir / "elx" / "TransformParameters.1.txt";
  const auto ours = read_elastix_transform(tp);
  REQUIRE(ours->elements.size() == 2);
  CHECK(ours->elements[1].bspline->lattice.dims[2] == 1);
  const auto fixed = read_metaimage(dir / "fixed.mha").grid;
  const auto two_d = [&](const fs::path& t, const fs::path& out) {
    fs::create_directories(out);
    REQUIRE(run("transformix -tp '" + t.string() + "' -def all -out '" + out.string() + "' -threads 1", out / "stdout.txt") == 0);
    Volume v = read_metaimage(out / "deformationField.mha");
    REQUIRE(v.components == 2);
    return v;
  };
  const Volume theirs = two_d(tp, dir / "tfx");
  const auto mine = ours->to_field(fixed);
  double worst = 0, largest = 0;
  for (std::int64_t i = 0; i < fixed.voxel_count(); ++i) {
    worst = std::max({worst, double(std::abs(mine->data[3 * i] + theirs.data[2 * i])),
                      double(std::abs(mine->data[3 * i + 1] + theirs.data[2 * i + 1])), double(std::abs(mine->data[3 * i + 2]))});
    largest = std::max(largest, double(std::abs(theirs.data[2 * i])));
  }
  CHECK(largest > 0.5);
  CHECK(worst < 1e-3);
  // Written back (planar: a 2D file), transformix gives the same 2D field.
  write_elastix_transform(*ours, dir / "ours" / "t.txt", &fixed);
  CHECK(ElastixParameters::read(dir / "ours" / "t.txt").text("FixedImageDimension") == "2");
  const Volume again = two_d(dir / "ours" / "t.txt", dir / "tfx2");
  double back = 0;
  for (std::size_t i = 0; i < again.data.size(); ++i) back = std::max(back, double(std::abs(again.data[i] - theirs.data[i])));
  CHECK(back < 1e-3);
}
