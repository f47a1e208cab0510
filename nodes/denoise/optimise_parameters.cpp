#include "nodes/denoise/optimise_parameters.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "nodes/denoise/diffusion.h"
#include "nodes/denoise/nelder_mead.h"
#include "nodes/denoise/rician.h"
#include "nodes/denoise/sure.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::ordered_sum;

namespace {

constexpr std::int64_t kMinSureVoxels = 100;  // fewer and the SURE estimate is mostly its own noise
// SURE refines (lambda0, sigma0) only when it sees this share of the object: measured on colin27, refining
// on the voxels above 3 sigma when they are 83% of the head (3D sigma 15) or less raised the whole-image MSE.
constexpr double kMinSureCoverage = 0.95;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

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

double mse(const Image& a, const Image& b) {
  const double s = ordered_sum(static_cast<std::int64_t>(a.data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    double acc = 0;
    for (std::int64_t v = lo; v < hi; ++v) {
      const double d = static_cast<double>(a.data[v]) - b.data[v];
      acc += d * d;
    }
    return acc;
  });
  return s / static_cast<double>(std::max<std::size_t>(a.data.size(), 1));
}

struct SureRefinement {
  std::vector<double> x;          ///< refined search point
  double start = 0, refined = 0;  ///< SURE at the model's optimum and at x
  int evaluations = 0;
  std::string region;  ///< the grid SURE was summed over
};

// The model's optimum is only as good as the piecewise-constant pseudo truth is like the anatomy: at low
// noise, where the anatomy's texture matters most, it misses the truth's optimum (colin27 3D sigma 5:
// lambda0 1.01, sigma0 0 against 1.37, 0.36). SURE ranks (lambda0, sigma0) as the true MSE does over the
// voxels it sees, so where those are the whole object a short Nelder-Mead on it from the model's optimum
// closes that gap; on a centred cube, as two diffusions of a whole volume per step would cost too much.
// Nothing when the cube has too few voxels above 3 sigma (said in the log).
std::optional<SureRefinement> refine_by_sure(const Image& image_whole, const OptimiseParametersParams& p,
                                             const std::function<DiffusionSchedule(const std::vector<double>&)>& at,
                                             const std::vector<double>& x_model, const std::vector<double>& lower,
                                             const std::vector<double>& upper, bool median, double model_mse,
                                             const Context& ctx) {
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
    const double f = chain_sure(image, probe, at(x), p.noise_sigma, median, null_context());
    if (r.evaluations++ == 0) r.start = f;  // Nelder-Mead evaluates its start first
    return f;
  };
  const std::vector<double> step{0.25, 0.25};  // +-28% in lambda0, a quarter mm in sigma0
  // Nelder-Mead may pass its budget by the steps of its last iteration.
  const NelderMeadResult nm =
      nelder_mead(sure, x_model, step, lower, upper, p.refine_evaluations, 1e-3 * std::abs(model_mse), 1e-2);
  r.x = nm.x;
  r.refined = nm.f;
  r.region = image.grid.describe();
  return r;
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
  if (!in.noisy->grid.same_geometry(in.truth->grid, 1e-4))
    throw Error("noisy model (" + in.noisy->grid.describe() + ") and truth (" + in.truth->grid.describe() +
                    ") are not on the same grid",
                "connect the synthetic model made from this pseudo ground truth");
  const Image noisy = optimisation_region(*in.noisy, p.region, p.slice_index, p.subvolume_vox);
  const Image truth = optimisation_region(*in.truth, p.region, p.slice_index, p.subvolume_vox);

  DiffusionSchedule base;
  base.alpha = p.alpha;
  base.beta = p.beta;
  base.m = p.m;
  base.scheme = scheme_named(p.scheme);
  base.dt = p.dt;
  base.max_time = p.max_time;
  base.tolerance = p.tolerance;
  // Search coordinates: x0 = ln(lambda0 / noise_sigma), x1 = sigma0 in mm.
  const std::vector<double> lower{std::log(p.lambda0_per_sigma[0]), p.sigma0_range_mm[0]};
  const std::vector<double> upper{std::log(p.lambda0_per_sigma[1]), p.sigma0_range_mm[1]};
  const double mse_start = mse(bias_correct(noisy, p.noise_sigma), truth);
  const int g = p.grid_points;
  const std::vector<double> step{(upper[0] - lower[0]) / std::max(g - 1, 1), (upper[1] - lower[1]) / std::max(g - 1, 1)};
  int evaluations = 0;
  auto schedule_at = [&](const std::vector<double>& x) {
    DiffusionSchedule s = base;
    s.lambda0 = p.noise_sigma * std::exp(x[0]);
    s.sigma0_mm = x[1];
    return s;
  };
  // The grid, then Nelder-Mead from its best point, on the chain with or without the final median.
  auto search = [&](bool with_median, double progress_from, double progress_to) {
    auto cost = [&](const std::vector<double>& x) {
      return mse(diffusion_chain(noisy, schedule_at(x), p.noise_sigma, with_median, null_context()), truth);
    };
    std::vector<std::vector<double>> points;
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j) {
        const double fi = g == 1 ? 0.5 : double(i) / (g - 1), fj = g == 1 ? 0.5 : double(j) / (g - 1);
        points.push_back({lower[0] + fi * (upper[0] - lower[0]), lower[1] + fj * (upper[1] - lower[1])});
      }
    std::vector<double> values(points.size());
    parallel_for(0, static_cast<std::int64_t>(points.size()), 1, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t i = lo; i < hi; ++i) values[i] = cost(points[i]);
    });
    const double mid = 0.5 * (progress_from + progress_to);
    ctx.progress(mid);
    ctx.check_cancelled();
    const auto best = static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin());
    evaluations += static_cast<int>(points.size());
    int local = 0;
    auto counted = [&](const std::vector<double>& x) {
      ctx.check_cancelled();
      ++evaluations;
      ctx.progress(mid + (progress_to - mid) * std::min(1.0, double(local++) / std::max(p.max_evaluations, 1)));
      return cost(x);
    };
    NelderMeadResult nm{points[best], values[best], 0, true};
    if (p.max_evaluations > 0)
      nm = nelder_mead(counted, points[best], step, lower, upper, p.max_evaluations, 1e-4 * values[best], 1e-2);
    if (nm.f > values[best]) nm.x = points[best], nm.f = values[best];
    return nm;
  };

  const bool median_allowed = p.median_threshold > 0 && p.noise_sigma > p.median_threshold;
  bool median_scored = median_allowed;
  std::vector<std::uint8_t> mask;  // the voxels SURE sees on the whole image; empty = no SURE
  if (in.image && (median_allowed || p.refine_evaluations > 0)) {
    if (!in.image->grid.same_geometry(in.truth->grid, 1e-4))
      throw Error("the real image (" + in.image->grid.describe() + ") and the pseudo ground truth (" +
                      in.truth->grid.describe() + ") are not on the same grid",
                  "connect the image the pseudo ground truth was classified from");
    mask = sure_mask(*in.image, p.noise_sigma);
    const auto seen = std::count(mask.begin(), mask.end(), std::uint8_t{1});
    if (seen < kMinSureVoxels) {
      ctx.log("warning: only " + std::to_string(seen) + " voxels of the image exceed 3 sigma (" +
              fmt(3 * p.noise_sigma) + "), too few for SURE: the median is kept, as the threshold rule says, and " +
              "the model's optimum is not refined");
      mask.clear();
    }
  }
  const bool sure_usable = !mask.empty();
  const double coverage = sure_usable ? sure_coverage(mask, *in.truth) : 0.0;
  const bool decide = sure_usable && median_allowed;
  NelderMeadResult nm = search(median_scored, 0.0, decide ? 0.4 : median_scored ? 0.5 : 1.0);
  if (median_scored && !(nm.f < mse_start)) {
    // On the synthetic model the median alone costs more than any diffusion before it removes (it happens
    // near the threshold, where little noise is left to remove), so the score no longer ranks (lambda0,
    // sigma0): rank them by the diffusion alone, the thesis's objective, as the median is still applied.
    ctx.log("the chain with its median cannot beat the unfiltered model (MSE " + fmt(nm.f) + " vs " + fmt(mse_start) +
            "); optimising the diffusion without the median instead");
    median_scored = false;
    nm = search(false, 0.4, 0.8);
  }
  bool median = true;  // no veto unless SURE is asked: filter.median's own threshold then decides
  double sure_median = 0, sure_plain = 0;
  if (decide) {
    // Whether the median helps depends on the image (it erases anatomy finer than its window: on 1.6 mm
    // voxels it costs more than it removes), which the piecewise-constant model cannot show. So both chains,
    // each with its own optimum, are scored on the real image by SURE, which needs no truth.
    const NelderMeadResult plain = median_scored ? search(false, 0.4, 0.8) : nm;
    const Image& image = *in.image;
    const SureProbe probe = make_sure_probe(image, p.noise_sigma, std::move(mask));
    if (plain.x == nm.x) {  // after the fallback: one schedule, so one pair of diffusions serves both
      const MedianSure both = chain_sure_with_and_without_median(image, probe, schedule_at(nm.x), p.noise_sigma, ctx);
      sure_median = both.with_median, sure_plain = both.without;
    } else {
      sure_median = chain_sure(image, probe, schedule_at(nm.x), p.noise_sigma, true, ctx);
      sure_plain = chain_sure(image, probe, schedule_at(plain.x), p.noise_sigma, false, ctx);
    }
    median = sure_median < sure_plain;
    ctx.log(std::string("median ") + (median ? "kept" : "dropped") + ": estimated MSE on the image " +
            fmt(sure_median) + " with it, " + fmt(sure_plain) + " without (SURE over " + image.grid.describe() + ")");
    if (!median) nm = plain, median_scored = false;
  }
  const double model_mse = nm.f;
  std::optional<SureRefinement> refinement;
  if (sure_usable && p.refine_evaluations > 0 && coverage < kMinSureCoverage) {
    ctx.log("(lambda0, sigma0) not refined on the image: only " + fmt(100 * coverage) +
            "% of the object (the pseudo ground truth above its background class) exceeds 3 sigma, and SURE, which "
            "sees only those voxels, would trade the darker tissue for them");
  } else if (sure_usable && p.refine_evaluations > 0) {
    const bool chain_median = median_allowed && median;  // the chain the graph runs (median_threshold)
    if (auto r = refine_by_sure(*in.image, p, schedule_at, nm.x, lower, upper, chain_median, model_mse, ctx)) {
      const DiffusionSchedule from = schedule_at(nm.x), to = schedule_at(r->x);
      ctx.log("refined on the image by SURE over " + r->region + ": lambda0 " + fmt(from.lambda0) + " -> " +
              fmt(to.lambda0) + ", sigma0 " + fmt(from.sigma0_mm) + " -> " + fmt(to.sigma0_mm) +
              " mm, estimated MSE " + fmt(r->start) + " -> " + fmt(r->refined) + " after " +
              std::to_string(r->evaluations) + " evaluations");
      nm.x = r->x;
      refinement = *r;
    }
  }
  ctx.progress(1.0);
  const DiffusionSchedule chosen = schedule_at(nm.x);
  const double lambda0 = chosen.lambda0, sigma0 = chosen.sigma0_mm;
  const bool improved = nm.f < mse_start;
  const bool on_boundary = std::abs(nm.x[0] - lower[0]) < 1e-3 || std::abs(nm.x[0] - upper[0]) < 1e-3 ||
                           (upper[1] > lower[1] && std::abs(nm.x[1] - upper[1]) < 1e-3);
  ctx.log("optimised lambda0 = " + fmt(lambda0) + " intensity/mm, sigma0 = " + fmt(sigma0) +
          " mm: model MSE " + fmt(model_mse) + " (unfiltered " + fmt(mse_start) + ") after " +
          std::to_string(evaluations) + " diffusions on " + noisy.grid.describe());
  if (!improved)
    ctx.log("warning: the optimiser could not improve on the unfiltered image (MSE " + fmt(mse_start) +
            "); the parameters returned do no better than no diffusion: check noise_sigma and the pseudo ground truth");
  if (on_boundary)
    ctx.log("warning: the optimum lies on the edge of the search range (lambda0_per_sigma " +
            fmt(p.lambda0_per_sigma[0]) + ".." + fmt(p.lambda0_per_sigma[1]) + ", sigma0_range_mm " +
            fmt(p.sigma0_range_mm[0]) + ".." + fmt(p.sigma0_range_mm[1]) + "): widen it");
  auto out = std::make_shared<Scalars>();
  out->set("lambda0", lambda0, "intensity/mm")
      .set("sigma0", sigma0, "mm")
      .set("mse", nm.f, "intensity^2")
      .set("mse_start", mse_start, "intensity^2")
      .set("evaluations", evaluations)
      .set("improved", improved ? 1.0 : 0.0)
      .set("median_scored", median_scored ? 1.0 : 0.0)
      .set("median", median ? 1.0 : 0.0)
      .set("on_boundary", on_boundary ? 1.0 : 0.0);
  if (decide) out->set("sure_median", sure_median, "intensity^2").set("sure_plain", sure_plain, "intensity^2");
  if (sure_usable) out->set("sure_coverage", coverage);
  if (refinement)
    out->set("sure_start", refinement->start, "intensity^2")
        .set("sure_refined", refinement->refined, "intensity^2")
        .set("sure_evaluations", refinement->evaluations);
  return {out};
}

NodeType optimise_parameters_node() {
  return NodeSpec<OptimiseParametersIn, OptimiseParametersOut, OptimiseParametersParams>("denoise.optimise_parameters", 3)
      .doc("Finds the anisotropic diffusion's (lambda0, sigma0) minimising MSE(bias_correct(diffuse(noisy)), truth) "
           "(thesis 3.3.4, eq. 3.17): a grid_points^2 grid (lambda0 log-spaced in multiples of noise_sigma, sigma0 "
           "linear), evaluated in parallel, then Nelder-Mead from the best grid point. By default it works on the "
           "middle axial slice of a 3D volume, as the thesis did. Reports when it cannot beat the unfiltered image "
           "or its optimum is on the edge of the range. With median_threshold it scores the chain's output, median "
           "included, and falls back to the diffusion alone when that cannot beat the unfiltered model. Given the "
           "real image too, it also optimises the chain without the median and keeps the one whose MSE on the "
           "real image, estimated by Monte-Carlo SURE (Ramani, Blu & Unser 2008) over the voxels above 3 sigma, is "
           "lower; output median says which (bind filter.median's apply to it). Then, where the voxels above 3 "
           "sigma are at least 95% of the object (the pseudo ground truth above its background class), "
           "Nelder-Mead refines (lambda0, sigma0) from the model's optimum for refine_evaluations steps of the "
           "same SURE over a centred cube of the image and returns the refined pair (mse stays the model's); "
           "where they are fewer SURE would favour the bright tissue, and the model's optimum is kept. The "
           "schedule params must match "
           "the diffusion node's.")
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
             "edge of the centred cube of the image SURE refines on (a 2D image: whole)")
      .param("alpha", &OptimiseParametersParams::alpha, "mm^2", in_range(0.0, 1e6), "lambda decay time")
      .param("beta", &OptimiseParametersParams::beta, "mm^2", in_range(0.0, 1e6), "sigma ramp length; 0 = constant")
      .param("m", &OptimiseParametersParams::m, "", in_range(1, 6), "Weickert exponent")
      .choice("scheme", &OptimiseParametersParams::scheme, {"aos", "explicit"}, "time stepping of the diffusion")
      .param("dt", &OptimiseParametersParams::dt, "mm^2", at_least(0.0), "time step; 0 = the scheme's default")
      .param("max_time", &OptimiseParametersParams::max_time, "mm^2", in_range(0.0, 1e6), "diffusion time cap")
      .param("tolerance", &OptimiseParametersParams::tolerance, "", in_range(0.0, 1.0), "diffusion convergence")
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
