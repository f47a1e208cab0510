#include "nodes/register/elastix.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "nodes/image/interpolate.h"
#include "nodes/io/elastix_parameters.h"
#include "nodes/io/elastix_transform.h"
#include "nodes/io/metaimage.h"
#include "nodes/io/text_lines.h"
#include "nodes/register/elastix_process.h"

namespace mf::nodes::registration {

namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> stage_list(const std::string& stages) {
  if (stages == "affine") return {"affine"};
  if (stages == "bspline") return {"bspline"};
  return {"affine", "bspline"};
}

void check_inputs(const ElastixIn& in) {
  for (const auto* img : {in.fixed.get(), in.moving.get()})
    for (int a = 0; a < 3; ++a)
      if (img->grid.dims[a] < 4)
        throw Error("register.elastix registers 3D images; an input is " + img->grid.describe(),
                    "give volumes of at least 4 voxels on every axis (2D images: register.affine and register.ffd_level)");
  const auto [mn, mx] = std::minmax_element(in.moving->data.begin(), in.moving->data.end());
  if (!(*mx > *mn))
    throw Error("the moving image has no contrast (every voxel is " + io::elastix_number(*mn) + ")",
                "check that the right file is connected to `moving`");
  if (in.fixed_mask) {
    require_same_grid(in.fixed_mask->grid, in.fixed->grid, "input 'fixed_mask'", "input 'fixed'");
    if (std::none_of(in.fixed_mask->data.begin(), in.fixed_mask->data.end(), [](float v) { return v > 0.5f; }))
      throw Error("the fixed mask is empty",
                  "a mask voxel counts when its value is above 0.5; connect a mask of the fixed image's foreground");
  }
}

// "Final metric value  = X" lines of elastix.log, one per stage.
std::vector<double> final_metrics(const std::string& log) {
  std::vector<double> out;
  const std::string key = "Final metric value";
  for (std::size_t at = log.find(key); at != std::string::npos; at = log.find(key, at + 1)) {
    const auto eq = log.find('=', at);
    const auto end = log.find('\n', eq);
    double v = 0;
    if (eq != std::string::npos && io::parse_double(log.substr(eq + 1, end - eq - 1), v)) out.push_back(v);
  }
  return out;
}

// Iterations elastix made in one stage: the data lines of its IterationInfo.<stage>.R<r>.txt files.
int stage_iterations(const fs::path& out, std::size_t stage, int resolutions) {
  int n = 0;
  for (int r = 0; r < resolutions; ++r) {
    std::ifstream in(out / ("IterationInfo." + std::to_string(stage) + ".R" + std::to_string(r) + ".txt"));
    std::string line;
    std::int64_t number = 0;
    while (std::getline(in, line))  // the header line is "1:ItNr 2:Metric ..."
      if (io::parse_int(line.substr(0, line.find_first_of(" \t")), number)) ++n;
  }
  return n;
}

// The lines of elastix's output that say what went wrong (for the error message).
std::string error_lines(const std::string& log) {
  std::istringstream s(log);
  std::string line, out;
  while (std::getline(s, line))
    if (line.find("ERROR") != std::string::npos || line.find("Description:") != std::string::npos ||
        line.find("Error") != std::string::npos) {
      const auto first = line.find_first_not_of(" \t");
      if (first != std::string::npos) out += (out.empty() ? "" : "; ") + line.substr(first);
      if (out.size() > 400) break;
    }
  return out.empty() ? "no message" : out;
}

}  // namespace

std::string elastix_parameter_text(const std::string& stage, bool first, const ElastixParams& p) {
  using io::elastix_line;
  using io::elastix_numbers_line;
  const bool bspline = stage == "bspline";
  std::string t = "// register.elastix, stage " + stage + "\n";
  for (const char* k : {"FixedInternalImagePixelType", "MovingInternalImagePixelType", "ResultImagePixelType"})
    t += elastix_line(k, {"\"float\""});
  t += elastix_line("FixedImageDimension", {"3"}) + elastix_line("MovingImageDimension", {"3"}) +
       elastix_line("UseDirectionCosines", {"\"true\""}) + elastix_line("Registration", {"\"MultiResolutionRegistration\""}) +
       elastix_line("Interpolator", {"\"BSplineInterpolator\""}) + elastix_line("BSplineInterpolationOrder", {"1"}) +
       elastix_line("ResampleInterpolator", {"\"FinalBSplineInterpolator\""}) + elastix_line("FinalBSplineInterpolationOrder", {"3"}) +
       elastix_line("Resampler", {"\"DefaultResampler\""}) + elastix_line("FixedImagePyramid", {"\"FixedSmoothingImagePyramid\""}) +
       elastix_line("MovingImagePyramid", {"\"MovingSmoothingImagePyramid\""}) +
       elastix_line("Optimizer", {"\"AdaptiveStochasticGradientDescent\""}) +
       elastix_line("Transform", {bspline ? "\"BSplineTransform\"" : "\"AffineTransform\""}) +
       elastix_line("Metric", {p.metric == "mi" ? "\"AdvancedMattesMutualInformation\"" : "\"AdvancedMeanSquares\""}) +
       elastix_numbers_line("NumberOfHistogramBins", {double(p.histogram_bins)}) + elastix_line("HowToCombineTransforms", {"\"Compose\""}) +
       elastix_line("ErodeMask", {"\"false\""}) + elastix_numbers_line("NumberOfResolutions", {double(p.resolutions)}) +
       elastix_numbers_line("MaximumNumberOfIterations", {double(bspline ? p.bspline_iterations : p.affine_iterations)}) +
       elastix_numbers_line("NumberOfSpatialSamples", {double(p.samples)}) + elastix_line("NewSamplesEveryIteration", {"\"true\""}) +
       elastix_line("ImageSampler", {"\"RandomCoordinate\""}) + elastix_numbers_line("RandomSeed", {double(p.seed)}) +
       elastix_line("DefaultPixelValue", {"0"}) + elastix_line("WriteResultImage", {"\"false\""}) +
       elastix_line("ResultImageFormat", {"\"mha\""});
  if (!bspline) {
    t += elastix_line("AutomaticScalesEstimation", {"\"true\""});
    if (first)
      t += elastix_line("AutomaticTransformInitialization", {"\"true\""}) +
           elastix_line("AutomaticTransformInitializationMethod", {"\"CenterOfGravity\""});
    return t;
  }
  if (p.grid_spacing_mm > 0) t += elastix_numbers_line("FinalGridSpacingInPhysicalUnits", std::vector<double>(3, p.grid_spacing_mm));
  else t += elastix_numbers_line("FinalGridSpacingInVoxels", std::vector<double>(3, p.grid_spacing_vox));
  std::vector<double> schedule;  // the spacing halves each resolution, as the peer's 8 4 2 1
  for (int r = p.resolutions - 1; r >= 0; --r) schedule.push_back(double(1 << r));
  return t + elastix_numbers_line("GridSpacingSchedule", schedule);
}

ElastixOut elastix_run(const ElastixIn& in, const ElastixParams& p, const Context& ctx) {
  check_inputs(in);
  const fs::path exe = find_elastix_executable();
  const TempFolder tmp("mf_elastix_");
  io::write_metaimage({in.fixed->grid, 1, in.fixed->data}, tmp / "fixed.mha");
  io::write_metaimage({in.moving->grid, 1, in.moving->data}, tmp / "moving.mha");
  std::vector<std::string> args{"-f", (tmp / "fixed.mha").string(), "-m", (tmp / "moving.mha").string()};
  if (in.fixed_mask) {
    io::Volume mask{in.fixed_mask->grid, 1, in.fixed_mask->data};
    for (auto& v : mask.data) v = v > 0.5f ? 1.0f : 0.0f;
    io::write_metaimage(mask, tmp / "fixed_mask.mha");
    args.insert(args.end(), {"-fMask", (tmp / "fixed_mask.mha").string()});
  }
  // An incoming transform goes in as elastix's initial transform (-t0): elastix composes onto it, and
  // places its B-spline grid over the fixed image mapped through it.
  std::size_t init_files = 0;
  if (in.init && !in.init->elements.empty()) {
    const fs::path init = tmp / "init" / "init.txt";
    io::write_elastix_transform(*in.init, init, &in.fixed->grid, ctx);
    init_files = in.init->elements.size();
    args.insert(args.end(), {"-t0", init.string()});
  }
  const auto stages = stage_list(p.stages);
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const fs::path file = tmp / ("parameters." + std::to_string(s) + ".txt");
    std::ofstream out(file, std::ios::binary);
    out << elastix_parameter_text(stages[s], s == 0, p);
    out.close();
    if (!out) throw Error("cannot write '" + file.string() + "'", "check the space in the temporary folder (TMPDIR)");
    args.insert(args.end(), {"-p", file.string()});
  }
  fs::create_directory(tmp / "out");
  const int threads = p.threads > 0 ? p.threads : std::max(1, ctx.threads());
  args.insert(args.end(), {"-out", (tmp / "out").string(), "-threads", std::to_string(threads)});
  ctx.progress(0.05);
  const int status = run_process(exe, args, tmp.path(), tmp / "stdout.txt", ctx);
  const fs::path result = tmp / "out" / ("TransformParameters." + std::to_string(stages.size() - 1) + ".txt");
  if (status != 0 || !fs::exists(result))
    throw Error("elastix failed (exit status " + std::to_string(status) + "): " + error_lines(read_text(tmp / "stdout.txt")),
                "check that the images overlap in world space (`morphflow info`) and the params (fewer resolutions for "
                "small images)");
  ctx.progress(0.9);
  auto transform = io::read_elastix_transform(result, ctx);
  if (transform->elements.size() != init_files + stages.size())
    throw Error("elastix's result holds " + std::to_string(transform->elements.size()) + " transforms, not the " +
                    std::to_string(init_files + stages.size()) + " expected",
                "this is a bug in register.elastix; report it with the elastix version");
  // The incoming elements exactly as given (their files hold padded lattices and shortest-form numbers).
  for (std::size_t i = 0; i < init_files; ++i) transform->elements[i] = in.init->elements[i];
  transform->domain = in.fixed->grid;
  auto warped = std::make_shared<Image>(warp_image(*in.moving, in.fixed->grid, *transform, Interpolation::Linear, 0.0f));
  auto stats = std::make_shared<Scalars>();
  const auto metrics = final_metrics(read_text(tmp / "out" / "elastix.log"));
  int total = 0;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const int its = stage_iterations(tmp / "out", s, p.resolutions);
    total += its;
    stats->set(stages[s] + "_iterations", its);
    if (s < metrics.size()) stats->set(stages[s] + "_metric_final", metrics[s]);
  }
  if (!metrics.empty()) stats->set("metric_final", metrics.back());
  stats->set("iterations", total);
  return {transform, warped, stats};
}

NodeType elastix_node() {
  return NodeSpec<ElastixIn, ElastixOut, ElastixParams>("register.elastix", 1)
      .doc("Registration by the elastix executable (Debian package elastix): affine then B-spline with the benchmark "
           "peer's settings, in a private temporary folder; the result is read back into a transform chain.")
      .input("fixed", &ElastixIn::fixed, "the atlas image (the transform's domain)")
      .input("moving", &ElastixIn::moving, "the patient image")
      .optional_input("init", &ElastixIn::init, "incoming fixed -> moving transform, elastix's -t0 (e.g. register.affine's)")
      .optional_input("fixed_mask", &ElastixIn::fixed_mask, "elastix samples where this is above 0.5 (-fMask)")
      .output("transform", &ElastixOut::transform,
              "fixed -> moving world transform: [init..., affine, bspline], the order in which elastix composes them")
      .output("warped", &ElastixOut::warped, "moving resampled on the fixed grid through the transform (linear)")
      .output("stats", &ElastixOut::stats,
              "metric_final and iterations (all stages), <stage>_metric_final and <stage>_iterations per stage")
      .choice("stages", &ElastixParams::stages, {"affine+bspline", "affine", "bspline"}, "elastix parameter files run in turn")
      .choice("metric", &ElastixParams::metric, {"ms", "mi"}, "AdvancedMeanSquares, or AdvancedMattesMutualInformation")
      .param("grid_spacing_vox", &ElastixParams::grid_spacing_vox, "voxels", in_range(1.0, 1000.0),
             "final B-spline control spacing in fixed-image voxels (FinalGridSpacingInVoxels)")
      .param("grid_spacing_mm", &ElastixParams::grid_spacing_mm, "mm", in_range(0.0, 1000.0),
             "> 0: the final control spacing in mm instead (FinalGridSpacingInPhysicalUnits)")
      .param("resolutions", &ElastixParams::resolutions, "", in_range(1, 8),
             "pyramid levels; the control spacing halves each level (GridSpacingSchedule 2^(n-1) .. 1)")
      .param("affine_iterations", &ElastixParams::affine_iterations, "", in_range(1, 100000), "affine iterations per level")
      .param("bspline_iterations", &ElastixParams::bspline_iterations, "", in_range(1, 100000), "B-spline iterations per level")
      .param("samples", &ElastixParams::samples, "", in_range(100, 10000000), "random samples per iteration")
      .param("histogram_bins", &ElastixParams::histogram_bins, "", in_range(4, 512), "Mattes MI histogram bins (mi only)")
      .param("seed", &ElastixParams::seed, "", in_range(0, 2147483647), "elastix's RandomSeed (its sampling)")
      .param("threads", &ElastixParams::threads, "", in_range(0, 1024),
             "elastix's -threads; 0 = the run's thread budget (elastix 5.0.1 gave the same result for 1 and 2)")
      .run(&elastix_run);
}

}  // namespace mf::nodes::registration
