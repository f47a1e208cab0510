#include "nodes/denoise/optimise_parameters.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "nodes/denoise/diffusion_spec.h"
#include "nodes/denoise/format.h"
#include "nodes/denoise/model_search.h"
#include "nodes/denoise/sure.h"

namespace mf::nodes::denoise {

namespace {

constexpr std::int64_t kMinSureVoxels = 100;  // fewer and the SURE estimate is mostly its own noise
// SURE refines (lambda0, sigma0) only when it sees this share of the object: measured on colin27, refining
// on the voxels above 3 sigma when they are 83% of the head (3D sigma 15) or less raised the whole-image MSE.
constexpr double kMinSureCoverage = 0.95;

Image crop(const Image& img, const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& size) {
  Grid g = img.grid;
  g.dims = size;
  g.origin = img.grid.to_world({double(lo[0]), double(lo[1]), double(lo[2])});
  Image out(g);
  for (std::int64_t k = 0; k < size[2]; ++k)
    for (std::int64_t j = 0; j < size[1]; ++j) {
      const float* src = img.data.data() + img.grid.index(lo[0], lo[1] + j, lo[2] + k);
      std::copy(src, src + size[0], out.data.data() + g.index(0, j, k));
    }
  return out;
}

// The voxels of the real image SURE sums over (above 3 sigma), or none: no image, nothing that asks for SURE,
// or too few voxels to trust it (said in the log: then the median is kept and nothing is refined).
std::vector<std::uint8_t> sure_voxels(const OptimiseParametersIn& in, const OptimiseParametersParams& p,
                                      bool median_allowed, const Context& ctx) {
  if (!in.image || !(median_allowed || p.refine_evaluations > 0)) return {};
  require_same_grid(in.image->grid, in.truth->grid, "input 'image'", "input 'truth'");
  std::vector<std::uint8_t> mask = sure_mask(*in.image, p.noise_sigma);
  const auto seen = std::count(mask.begin(), mask.end(), std::uint8_t{1});
  if (seen >= kMinSureVoxels) return mask;
  ctx.log("warning: only " + std::to_string(seen) + " voxels of the image exceed 3 sigma (" + fmt(3 * p.noise_sigma) +
          "), too few for SURE: the median is kept, as the threshold rule says, and the model's optimum is not refined");
  return {};
}

struct ModelOptimum {
  NelderMeadResult nm;
  bool median_scored = false;  ///< nm scores the chain with its final median
};

// The optimum on the model, of the chain with its median when the threshold allows it. When that chain
// cannot beat the unfiltered model, the median alone costs more than any diffusion before it removes (it
// happens near the threshold, where little noise is left to remove), so the score no longer ranks (lambda0,
// sigma0): they are ranked by the diffusion alone, the thesis's objective, as the median is still applied.
ModelOptimum optimise_on_model(ModelSearch& search, bool median_allowed, bool decide, const Context& ctx) {
  ModelOptimum o{search.optimise(median_allowed, 0.0, decide ? 0.4 : median_allowed ? 0.5 : 1.0), median_allowed};
  if (o.median_scored && !(o.nm.f < search.mse_start())) {
    ctx.log("the chain with its median cannot beat the unfiltered model (MSE " + fmt(o.nm.f) + " vs " +
            fmt(search.mse_start()) + "); optimising the diffusion without the median instead");
    o = {search.optimise(false, 0.4, 0.8), false};
  }
  return o;
}

struct MedianDecision {
  double with_median = 0, without = 0;  ///< SURE of each chain on the image
  bool median() const { return with_median < without; }
};

// Whether the median helps depends on the image (it erases anatomy finer than its window: on 1.6 mm voxels
// it costs more than it removes), which the piecewise-constant model cannot show. So both chains, each with
// its own optimum on the model, are scored on the real image by SURE, which needs no truth; `o` becomes the
// plain chain's optimum when the median is dropped.
MedianDecision decide_median(const Image& image, std::vector<std::uint8_t> mask, ModelSearch& search, ModelOptimum& o,
                             double sigma, const Context& ctx) {
  const NelderMeadResult plain = o.median_scored ? search.optimise(false, 0.4, 0.8) : o.nm;
  const SureProbe probe = make_sure_probe(image, sigma, std::move(mask));
  MedianDecision d;
  if (plain.x == o.nm.x) {  // after the fallback: one schedule, so one pair of diffusions serves both
    const MedianSure both = chain_sure_with_and_without_median(image, probe, search.schedule_at(o.nm.x), sigma, ctx);
    d.with_median = both.with_median, d.without = both.without;
  } else {
    d.with_median = chain_sure(image, probe, search.schedule_at(o.nm.x), sigma, true, ctx);
    d.without = chain_sure(image, probe, search.schedule_at(plain.x), sigma, false, ctx);
  }
  ctx.log(std::string("median ") + (d.median() ? "kept" : "dropped") + ": estimated MSE on the image " +
          fmt(d.with_median) + " with it, " + fmt(d.without) + " without (SURE over " + image.grid.describe() + ")");
  if (!d.median()) o = {plain, false};
  return d;
}

struct SureRefinement {
  std::vector<double> x;          ///< refined search point
  double start = 0, refined = 0;  ///< SURE at the model's optimum and at x
  int evaluations = 0;
};

// The model's optimum is only as good as the piecewise-constant pseudo truth is like the anatomy: at low
// noise, where the anatomy's texture matters most, it misses the truth's optimum (colin27 3D sigma 5:
// lambda0 1.01, sigma0 0 against 1.37, 0.36). SURE ranks (lambda0, sigma0) as the true MSE does over the
// voxels it sees, so where those are the whole object (coverage) a short Nelder-Mead on it from the model's
// optimum closes that gap; on a centred cube, as two diffusions of a whole volume per step would cost too
// much. Nothing (said in the log) where SURE sees too little of the object or of the cube.
std::optional<SureRefinement> refine_by_sure(const Image& image_whole, double coverage, const ModelSearch& search,
                                             const ModelOptimum& o, bool median, const OptimiseParametersParams& p,
                                             const Context& ctx) {
  if (coverage < kMinSureCoverage) {
    ctx.log("(lambda0, sigma0) not refined on the image: only " + fmt(100 * coverage) +
            "% of the object (the pseudo ground truth above its background class) exceeds 3 sigma, and SURE, which "
            "sees only those voxels, would trade the darker tissue for them");
    return std::nullopt;
  }
  const Image image = optimisation_region(image_whole, "subvolume", -1, p.refine_subvolume_vox);
  std::vector<std::uint8_t> mask = sure_mask(image, p.noise_sigma);
  const auto seen = std::count(mask.begin(), mask.end(), std::uint8_t{1});
  if (seen < kMinSureVoxels) {
    ctx.log("warning: only " + std::to_string(seen) + " voxels of the image's centred " +
            std::to_string(p.refine_subvolume_vox) + "-voxel cube exceed 3 sigma: the model's optimum is not " +
            "refined (a larger refine_subvolume_vox sees more)");
    return std::nullopt;
  }
  const SureProbe probe = make_sure_probe(image, p.noise_sigma, std::move(mask));
  SureRefinement r;
  auto sure = [&](const std::vector<double>& x) {
    ctx.check_cancelled();
    ctx.progress(0.8 + 0.2 * std::min(1.0, double(r.evaluations) / p.refine_evaluations));
    const double f = chain_sure(image, probe, search.schedule_at(x), p.noise_sigma, median, null_context());
    if (r.evaluations++ == 0) r.start = f;  // Nelder-Mead evaluates its start first
    return f;
  };
  const std::vector<double> step{0.25, 0.25};  // +-28% in lambda0, a quarter mm in sigma0
  // Nelder-Mead may pass its budget by the steps of its last iteration.
  const NelderMeadResult nm = nelder_mead(sure, o.nm.x, step, search.lower, search.upper, p.refine_evaluations,
                                          1e-3 * std::abs(o.nm.f), 1e-2);
  r.x = nm.x;
  r.refined = nm.f;
  const DiffusionSchedule from = search.schedule_at(o.nm.x), to = search.schedule_at(r.x);
  ctx.log("refined on the image by SURE over " + image.grid.describe() + ": lambda0 " + fmt(from.lambda0) + " -> " +
          fmt(to.lambda0) + ", sigma0 " + fmt(from.sigma0_mm) + " -> " + fmt(to.sigma0_mm) + " mm, estimated MSE " +
          fmt(r.start) + " -> " + fmt(r.refined) + " after " + std::to_string(r.evaluations) + " evaluations");
  return r;
}

// The summary and warnings in the log, and the output scalars.
OptimiseParametersOut report(const ModelSearch& search, const ModelOptimum& o, const std::optional<MedianDecision>& d,
                             const std::optional<double>& coverage, const std::optional<SureRefinement>& refinement,
                             const OptimiseParametersParams& p, const Context& ctx) {
  const std::vector<double>& x = refinement ? refinement->x : o.nm.x;
  const DiffusionSchedule chosen = search.schedule_at(x);
  const bool improved = o.nm.f < search.mse_start();
  const auto &lower = search.lower, &upper = search.upper;
  const bool on_boundary = std::abs(x[0] - lower[0]) < 1e-3 || std::abs(x[0] - upper[0]) < 1e-3 ||
                           (upper[1] > lower[1] && std::abs(x[1] - upper[1]) < 1e-3);
  ctx.log("optimised lambda0 = " + fmt(chosen.lambda0) + " intensity/mm, sigma0 = " + fmt(chosen.sigma0_mm) +
          " mm: model MSE " + fmt(o.nm.f) + " (unfiltered " + fmt(search.mse_start()) + ") after " +
          std::to_string(search.evaluations()) + " diffusions on " + search.grid().describe());
  if (!improved)
    ctx.log("warning: the optimiser could not improve on the unfiltered image (MSE " + fmt(search.mse_start()) +
            "); the parameters returned do no better than no diffusion: check noise_sigma and the pseudo ground truth");
  if (on_boundary)
    ctx.log("warning: the optimum lies on the edge of the search range (lambda0_per_sigma " +
            fmt(p.lambda0_per_sigma[0]) + ".." + fmt(p.lambda0_per_sigma[1]) + ", sigma0_range_mm " +
            fmt(p.sigma0_range_mm[0]) + ".." + fmt(p.sigma0_range_mm[1]) + "): widen it");
  auto out = std::make_shared<Scalars>();
  out->set("lambda0", chosen.lambda0, "intensity/mm")
      .set("sigma0", chosen.sigma0_mm, "mm")
      .set("mse", o.nm.f, "intensity^2")
      .set("mse_start", search.mse_start(), "intensity^2")
      .set("evaluations", search.evaluations())
      .set("improved", improved ? 1.0 : 0.0)
      .set("median_scored", o.median_scored ? 1.0 : 0.0)
      .set("median", !d || d->median() ? 1.0 : 0.0)  // no veto unless SURE decided: filter.median's threshold does
      .set("on_boundary", on_boundary ? 1.0 : 0.0);
  if (d) out->set("sure_median", d->with_median, "intensity^2").set("sure_plain", d->without, "intensity^2");
  if (coverage) out->set("sure_coverage", *coverage);
  if (refinement)
    out->set("sure_start", refinement->start, "intensity^2")
        .set("sure_refined", refinement->refined, "intensity^2")
        .set("sure_evaluations", refinement->evaluations);
  return {out};
}

}  // namespace

Image optimisation_region(const Image& img, const std::string& region, int slice_index, int subvolume_vox) {
  const auto& d = img.grid.dims;
  if (region == "all" || d[2] == 1) return img;
  if (region == "axial_slice") {
    const std::int64_t k = slice_index < 0 ? d[2] / 2 : slice_index;
    if (k >= d[2])
      throw Error("slice_index " + std::to_string(slice_index) + " is outside the image's " + std::to_string(d[2]) + " slices",
                  "use -1 for the middle slice or an index below " + std::to_string(d[2]));
    return crop(img, {0, 0, k}, {d[0], d[1], 1});
  }
  std::array<std::int64_t, 3> lo{}, size{};
  for (int a = 0; a < 3; ++a) {
    size[a] = std::min<std::int64_t>(d[a], subvolume_vox);
    lo[a] = (d[a] - size[a]) / 2;
  }
  return crop(img, lo, size);
}

OptimiseParametersOut optimise_parameters_run(const OptimiseParametersIn& in, const OptimiseParametersParams& p,
                                              const Context& ctx) {
  if (!(p.noise_sigma > 0))
    throw Error("noise_sigma is " + fmt(p.noise_sigma) + "; the optimiser needs the noise level",
                "bind it to the noise estimate, e.g. noise_sigma: {from: sigma.noise, key: sigma}");
  require_same_grid(in.noisy->grid, in.truth->grid, "input 'noisy'", "input 'truth'");
  ModelSearch search(optimisation_region(*in.noisy, p.region, p.slice_index, p.subvolume_vox),
                     optimisation_region(*in.truth, p.region, p.slice_index, p.subvolume_vox), p, ctx);
  const bool median_allowed = p.median_threshold > 0 && p.noise_sigma > p.median_threshold;
  std::vector<std::uint8_t> mask = sure_voxels(in, p, median_allowed, ctx);  // empty = no SURE
  std::optional<double> coverage;
  if (!mask.empty()) coverage = sure_coverage(mask, *in.truth);
  const bool decide = coverage && median_allowed;

  ModelOptimum o = optimise_on_model(search, median_allowed, decide, ctx);
  std::optional<MedianDecision> decision;
  if (decide) decision = decide_median(*in.image, std::move(mask), search, o, p.noise_sigma, ctx);
  std::optional<SureRefinement> refinement;
  if (coverage && p.refine_evaluations > 0)  // on the chain the graph runs (filter.median's threshold)
    refinement = refine_by_sure(*in.image, *coverage, search, o, median_allowed && (!decision || decision->median()),
                                p, ctx);
  ctx.progress(1.0);
  return report(search, o, decision, coverage, refinement, p, ctx);
}

NodeType optimise_parameters_node() {
  auto spec = NodeSpec<OptimiseParametersIn, OptimiseParametersOut, OptimiseParametersParams>(
      "denoise.optimise_parameters", 3)
      .doc("Finds the anisotropic diffusion's (lambda0, sigma0) minimising the chain's MSE on a synthetic model "
           "against its pseudo ground truth, by a coarse grid then Nelder-Mead (thesis 3.3.4, eq. 3.17). Given the "
           "real image, SURE on it decides whether the final median stays and, where it sees enough of the object, "
           "refines the pair (docs/denoising.md).")
      .input("noisy", &OptimiseParametersIn::noisy, "synthetic noisy model (denoise.synthetic_model)")
      .input("truth", &OptimiseParametersIn::truth, "its noise-free image (the FCM pseudo ground truth)")
      .optional_input("image", &OptimiseParametersIn::image,
                      "the real noisy image: SURE on it decides whether the median helps (with median_threshold) and "
                      "refines (lambda0, sigma0)")
      .output("params", &OptimiseParametersOut::params,
              "lambda0 (intensity/mm), sigma0 (mm), mse, mse_start, evaluations, improved, on_boundary, median_scored, "
              "median (0 = SURE says drop the final median, else 1), sure_median and sure_plain (with image), "
              "sure_coverage (share of the object above 3 sigma), sure_start, sure_refined and sure_evaluations (the "
              "refinement's estimated MSE before and after, and its SURE evaluations of two diffusions each)")
      .param("noise_sigma", &OptimiseParametersParams::noise_sigma, "intensity", at_least(0.0), "Rician noise sd")
      .param("lambda0_per_sigma", &OptimiseParametersParams::lambda0_per_sigma, "1/mm", in_range(1e-6, 1e6),
             "[lo, hi] search range of lambda0 / noise_sigma")
      .param("sigma0_range_mm", &OptimiseParametersParams::sigma0_range_mm, "mm", in_range(0.0, 50.0),
             "[lo, hi] search range of sigma0")
      .param("grid_points", &OptimiseParametersParams::grid_points, "", in_range(1, 50), "coarse grid points per axis")
      .param("max_evaluations", &OptimiseParametersParams::max_evaluations, "", in_range(0, 10000),
             "Nelder-Mead evaluations after the grid; 0 = grid only")
      .choice("region", &OptimiseParametersParams::region, {"all", "axial_slice", "subvolume"},
              "where to optimise: the whole image, one axial slice, or a centred cube")
      .param("slice_index", &OptimiseParametersParams::slice_index, "vox", in_range(-1, 100000), "axial slice; -1 = middle")
      .param("subvolume_vox", &OptimiseParametersParams::subvolume_vox, "vox", in_range(4, 100000), "cube edge")
      .param("median_threshold", &OptimiseParametersParams::median_threshold, "intensity", any_value(),
             "include the final 3^d median in the score when noise_sigma exceeds it; <= 0 = never (thesis)")
      .param("refine_evaluations", &OptimiseParametersParams::refine_evaluations, "", in_range(0, 1000),
             "with image: SURE evaluations of the local refinement on the image; 0 = the model's optimum (thesis)")
      .param("refine_subvolume_vox", &OptimiseParametersParams::refine_subvolume_vox, "vox", in_range(8, 100000),
             "edge of the centred cube of the image SURE refines on (a 2D image: whole)");
  return schedule_params(spec)
      .check([](const OptimiseParametersParams& p) -> std::pair<std::string, std::string> {
        if (p.lambda0_per_sigma.size() != 2 || !(p.lambda0_per_sigma[0] < p.lambda0_per_sigma[1]))
          return {"lambda0_per_sigma must be [lo, hi] with lo < hi", "e.g. lambda0_per_sigma: [0.03, 3]"};
        if (p.sigma0_range_mm.size() != 2 || !(p.sigma0_range_mm[0] <= p.sigma0_range_mm[1]))
          return {"sigma0_range_mm must be [lo, hi] with lo <= hi", "e.g. sigma0_range_mm: [0, 4]"};
        return {};
      })
      .run(&optimise_parameters_run);
}

}  // namespace mf::nodes::denoise
