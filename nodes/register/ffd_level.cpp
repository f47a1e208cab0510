#include "nodes/register/ffd_level.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "framework/context.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/interpolate.h"
#include "nodes/register/data_cost.h"
#include "nodes/register/ffd_refine.h"
#include "nodes/register/labels.h"
#include "nodes/register/metric.h"
#include "nodes/register/mrf.h"
#include "nodes/register/tree_dp.h"
#include "nodes/register/trws.h"
#include "nodes/register/working_field.h"
#include "nodes/types/sampling.h"

namespace mf::nodes::registration {

namespace {

// The images the data cost reads: fixed, mask and moving at the working spacing (anti-aliased), on a grid
// over the fixed image's whole extent.
struct WorkingImages {
  Image fixed, moving;
  std::unique_ptr<Image> mask;
};

// `img` anti-aliased for voxels of `smoothing` mm and resampled at `spacing` (neither finer than its own)
// over its whole extent.
Image smoothed_resample(const Image& img, double spacing, double smoothing) {
  std::array<double, 3> sigma, s;
  Grid g = img.grid;
  for (int a = 0; a < 3; ++a) {
    s[a] = img.grid.dims[a] > 1 ? std::max(spacing, img.grid.spacing[a]) : img.grid.spacing[a];
    const double scale = img.grid.dims[a] > 1 ? std::max(smoothing, s[a]) : s[a];
    sigma[a] = 0.5 * std::sqrt(std::max(0.0, scale * scale - img.grid.spacing[a] * img.grid.spacing[a]));
    if (img.grid.dims[a] > 1) {
      const double extent = img.grid.spacing[a] * static_cast<double>(img.grid.dims[a] - 1);
      g.dims[a] = static_cast<std::int64_t>(std::ceil(extent / s[a] - 1e-6)) + 1;
      g.spacing[a] = s[a];
    }
  }
  return warp_image(gaussian_blur(img, sigma), g, Transform(), Interpolation::Linear, 0.0f);
}

WorkingImages working_images(const FfdLevelIn& in, double spacing, double smoothing) {
  WorkingImages w;
  w.fixed = smoothed_resample(*in.fixed, spacing, smoothing);
  w.moving = smoothed_resample(*in.moving, spacing, smoothing);
  if (in.fixed_mask) {
    w.mask = std::make_unique<Image>(warp_image(*in.fixed_mask, w.fixed.grid, Transform(), Interpolation::Linear, 0.0f));
    if (std::none_of(w.mask->data.begin(), w.mask->data.end(), [](float v) { return v > 0.5f; }))
      throw Error("the fixed mask is empty at the working resolution", "connect a mask of the fixed image's foreground (values above 0.5)");
  }
  return w;
}

void check_lattice(const Grid& image, double spacing_mm) {
  for (int a = 0; a < 3; ++a) {
    if (image.dims[a] == 1) continue;
    const double extent = image.spacing[a] * static_cast<double>(image.dims[a] - 1);
    const auto inside = static_cast<std::int64_t>(std::ceil(extent / spacing_mm - 1e-9)) + 1;
    if (inside < 4) {
      std::ostringstream s;
      s << "spacing_mm " << spacing_mm << " leaves " << inside << " control points along axis " << a << " of the fixed image ("
        << extent << " mm)";
      throw Error(s.str(), "use at most " + std::to_string(static_cast<int>(extent / 3)) + " mm, so at least 4 control points span every axis");
    }
  }
}

// The (i, j, k) of voxel number v.
std::array<double, 3> voxel_index(const Grid& g, std::int64_t v) {
  return {double(v % g.dims[0]), double((v / g.dims[0]) % g.dims[1]), double(v / (g.dims[0] * g.dims[1]))};
}

// The incoming transform must not fold: the level composes onto it and could not undo a fold.
void check_incoming(const Transform& t, const Grid& lattice) {
  const TransformSampler s(t);
  std::vector<double> det(static_cast<std::size_t>(lattice.voxel_count()));
  parallel_for(0, lattice.voxel_count(), 256, [&](std::int64_t lo, std::int64_t hi) {
    std::array<double, 9> j;
    for (std::int64_t v = lo; v < hi; ++v) {
      s.apply_with_jacobian(lattice.to_world(voxel_index(lattice, v)), j);
      det[v] = j[0] * (j[4] * j[8] - j[5] * j[7]) - j[1] * (j[3] * j[8] - j[5] * j[6]) + j[2] * (j[3] * j[7] - j[4] * j[6]);
    }
  });
  // The first fold in index order, whatever the threads did.
  const auto fold = std::find_if(det.begin(), det.end(), [](double d) { return d <= 0; });
  if (fold != det.end()) {
    const auto x = lattice.to_world(voxel_index(lattice, fold - det.begin()));
    std::ostringstream msg;
    msg << "the incoming transform folds (det J = " << *fold << " at " << x[0] << ", " << x[1] << ", " << x[2] << " mm)";
    throw Error(msg.str(), "fix the level before this one: lower its max_displacement below 0.4 or raise its lambda");
  }
}

// u_p: each control point's displacement by the non-rigid part N of the chain T = A o N (A: the trailing
// affines), which the smoothness term regularises. Read from the level's working field u of T, as
// u_N(x) = A^-1 (x + u(x)) - x, rather than through the whole chain at every control point and cycle
// (on a 3 mm lattice over a 0.8 mm head that was a fifth of the level's time); control points beyond the
// working grid take the exact chain.
std::vector<std::array<float, 3>> nonrigid_offsets(const Transform& t, const Field& u, const Grid& lattice) {
  Transform nonrigid = t;
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity();  // the trailing affines, the last one leftmost
  while (!nonrigid.elements.empty() && nonrigid.elements.back().kind == TransformElement::Kind::Affine) {
    a = a * Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(nonrigid.elements.back().matrix.data());
    nonrigid.elements.pop_back();
  }
  const Eigen::Matrix4d a_inv = a.inverse();
  const TransformSampler exact(nonrigid);
  const IndexMap u_map(u.grid);
  std::vector<std::array<float, 3>> offsets(static_cast<std::size_t>(lattice.voxel_count()));
  parallel_for(0, lattice.voxel_count(), 256, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      const auto x = lattice.to_world(voxel_index(lattice, v));
      const auto t_u = u_map(x);
      bool inside = true;
      for (int k = 0; k < 3; ++k) inside = inside && t_u[k] >= 0 && t_u[k] <= static_cast<double>(u.grid.dims[k] - 1);
      std::array<double, 3> n;
      if (inside) {
        const auto d = sample_displacement(u, u_map, x);
        const Eigen::Vector4d y = a_inv * Eigen::Vector4d(x[0] + d[0], x[1] + d[1], x[2] + d[2], 1);
        n = {y[0], y[1], y[2]};
      } else {
        n = exact.apply(x);
      }
      offsets[v] = {static_cast<float>(n[0] - x[0]), static_cast<float>(n[1] - x[1]), static_cast<float>(n[2] - x[2])};
    }
  });
  return offsets;
}

double masked_metric(const Image& fixed, const Image& warped, const Image* mask, Metric metric) {
  std::vector<float> f_masked, m_masked;
  if (mask)
    for (std::size_t v = 0; v < fixed.data.size(); ++v)
      if (mask->data[v] > 0.5f) f_masked.push_back(fixed.data[v]), m_masked.push_back(warped.data[v]);
  const std::vector<float>& f = mask ? f_masked : fixed.data;  // no copy of a whole working image per cycle
  const std::vector<float>& m = mask ? m_masked : warped.data;
  if (metric != Metric::Nmi) return metric_cost(metric, f, m, nullptr, {});  // the range is the histogram's
  const auto [flo, fhi] = std::minmax_element(f.begin(), f.end());
  const auto [mlo, mhi] = std::minmax_element(m.begin(), m.end());
  return metric_cost(metric, f, m, nullptr, {64, *flo, *fhi + 1e-6, *mlo, *mhi + 1e-6});
}

}  // namespace

FfdLevelOut ffd_level_run(const FfdLevelIn& in, const FfdLevelParams& p, const Context& ctx) {
  const auto [mmn, mmx] = std::minmax_element(in.moving->data.begin(), in.moving->data.end());
  if (!(*mmx > *mmn)) throw Error("the moving image has no contrast (every voxel is " + std::to_string(*mmn) + ")",
                                  "check that the right file is connected to `moving`");
  check_lattice(in.fixed->grid, p.spacing_mm);
  if (p.refine_iterations > 0 && p.metric != "sad" && p.metric != "ssd")
    throw Error("refine_iterations is set but metric is " + p.metric + ": the continuous refinement has sad and ssd only",
                "set refine_iterations to 0, or metric to sad or ssd");
  // "mi" scores windows by pointwise MI under the level's global histogram; its level-wide figure is NMI.
  const bool pointwise_mi = p.metric == "mi";
  const Metric metric = pointwise_mi ? Metric::Nmi : metric_from_name(p.metric);
  const Grid lattice = covering_lattice(in.fixed->grid, p.spacing_mm);
  std::shared_ptr<const Transform> total = in.init ? in.init : std::make_shared<Transform>();
  check_incoming(*total, lattice);

  const double fixed_min_spacing = *std::min_element(in.fixed->grid.spacing.begin(), in.fixed->grid.spacing.end());
  // NMI needs many samples per window: a 16-bin joint histogram of the 125 samples a spacing/5 grid gives
  // is biased enough to move a correct affine (realreg case D, identity truth: mean |u| in the brain 0.22 mm
  // after the affine, 1.0 mm after the 40 mm level at spacing/5; 0.32 mm at spacing/10, 0.30 mm at
  // spacing/20, which on case A's 0.8 mm grid costs twice the time for the same head Dice).
  const double divisor = metric == Metric::Nmi && !pointwise_mi ? 10 : 5;
  // Never finer than the fixed image: a finer grid only samples the images' interpolants.
  const double working = std::max(fixed_min_spacing, p.working_spacing_mm > 0 ? p.working_spacing_mm : p.spacing_mm / divisor);
  const double smoothing = std::max(working, p.smoothing_mm);
  const WorkingImages w = working_images(in, working, smoothing);
  // The incoming chain (tens of B-spline elements) sampled exactly every three working voxels and
  // interpolated (cubic) between: its finest control spacing is at least twice this level's, ten working
  // voxels or more, so the working field loses under a hundredth of a voxel; the output transform stays
  // the exact chain.
  Field u = sampled_field(*total, w.fixed.grid, 3 * working);
  Image warped_w = warp_by_field(w.moving, u, Interpolation::Linear, 0.0f);
  const double metric_before = masked_metric(w.fixed, warped_w, w.mask.get(), metric);

  MrfGraph graph = grid_graph(static_cast<int>(lattice.dims[0]), static_cast<int>(lattice.dims[1]), static_cast<int>(lattice.dims[2]));
  std::vector<float> edge_weight(graph.edges.size());
  for (std::size_t e = 0; e < graph.edges.size(); ++e) {
    const double s = lattice.spacing[graph.edge_kind[e]];
    edge_weight[e] = static_cast<float>(p.lambda / (s * s));
  }
  std::vector<int> tree;
  if (p.solver == "tree") {
    std::vector<float> neg(edge_weight.size());
    for (std::size_t e = 0; e < neg.size(); ++e) neg[e] = -edge_weight[e];
    tree = spanning_tree(graph, neg);
  }

  auto stats = std::make_shared<Scalars>();
  std::array<double, 3> range;
  for (int a = 0; a < 3; ++a) range[a] = p.max_displacement * lattice.spacing[a];
  for (int c = 0; c < p.cycles; ++c) {
    ctx.check_cancelled();
    const auto labels = axis_labels(lattice, p.labels, range);
    Mrf mrf;
    mrf.graph = graph;
    mrf.num_labels = static_cast<int>(labels.size());
    std::unique_ptr<PmiTable> pmi;
    if (pointwise_mi) pmi = std::make_unique<PmiTable>(w.fixed, warped_w, w.mask.get());
    mrf.unary = data_cost(w.fixed, warped_w, w.mask.get(), lattice, labels, metric, p.support, pmi.get());
    DisplacementPairwise pair;
    pair.labels = labels;
    pair.node_offset = nonrigid_offsets(*total, u, lattice);
    pair.edge_weight = edge_weight;
    mrf.pairwise = std::move(pair);
    MrfSolution sol;
    if (p.solver == "tree") {
      sol = solve_tree(mrf, tree);
    } else {
      TrwsOptions o;
      o.max_iterations = p.solver_iterations;
      sol = solve_trws(mrf, o);
    }
    auto e = std::make_shared<BSplineField>(lattice);
    for (std::int64_t q = 0; q < lattice.voxel_count(); ++q)
      for (int a = 0; a < 3; ++a) e->coefficients[3 * q + a] = labels[sol.labels[q]][a];
    total = total->prepend(TransformElement::ffd(e));
    compose_elementary(u, *e);
    warped_w = warp_by_field(w.moving, u, Interpolation::Linear, 0.0f);
    const std::string k = "cycle" + std::to_string(c) + "_";
    stats->set(k + "energy", sol.energy).set(k + "lower_bound", sol.lower_bound)
        .set(k + "metric", masked_metric(w.fixed, warped_w, w.mask.get(), metric));
    for (int a = 0; a < 3; ++a) range[a] *= p.label_factor;
    ctx.progress(static_cast<double>(c + 1) / p.cycles);
  }
  if (p.refine_iterations > 0) {
    ctx.check_cancelled();
    RefineOptions o;
    o.iterations = p.refine_iterations;
    o.samples = p.refine_samples;
    o.metric = metric;
    const auto r = refine_elementary(w.fixed, warped_w, w.mask.get(), lattice, graph, edge_weight, nonrigid_offsets(*total, u, lattice), o);
    total = total->prepend(TransformElement::ffd(r.ffd));
    compose_elementary(u, *r.ffd);
    warped_w = warp_by_field(w.moving, u, Interpolation::Linear, 0.0f);
    stats->set("refine_energy_before", r.energy_before).set("refine_energy_after", r.energy_after)
        .set("refine_iterations", r.iterations).set("refine_evaluations", r.evaluations).set("refine_metric", masked_metric(w.fixed, warped_w, w.mask.get(), metric));
  }
  const auto folds = field_folds(u);
  stats->set("metric_before", metric_before).set("metric_after", masked_metric(w.fixed, warped_w, w.mask.get(), metric))
      .set("min_jacobian", folds.min_det).set("fold_fraction", static_cast<double>(folds.folded) / static_cast<double>(u.grid.voxel_count()))
      .set("control_points", static_cast<double>(lattice.voxel_count())).set("working_spacing_mm", working, "mm")
      .set("smoothing_mm", smoothing, "mm");
  auto out = std::make_shared<Transform>(*total);
  out->domain = in.fixed->grid;
  // What the level matched, at its working resolution: the moving image on the fixed grid at full
  // resolution is image.warp's job (one warp of the final transform, not one per level).
  return {out, std::make_shared<Image>(std::move(warped_w)), stats};
}

NodeType ffd_level_node() {
  return NodeSpec<FfdLevelIn, FfdLevelOut, FfdLevelParams>("register.ffd_level", 13)
      .doc("One cubic B-spline control-grid level: each cycle labels every control point with one of 6n+1 axis "
           "displacements (an MRF solved by TRW-S) and composes the resulting elementary FFD onto the transform; "
           "optionally one more, with continuous coefficients (refine_iterations).")
      .input("fixed", &FfdLevelIn::fixed, "the atlas image")
      .input("moving", &FfdLevelIn::moving, "the patient image")
      .optional_input("init", &FfdLevelIn::init, "incoming fixed -> moving transform (affine, earlier levels)")
      .optional_input("fixed_mask", &FfdLevelIn::fixed_mask, "data costs only where this is above 0.5")
      .output("transform", &FfdLevelOut::transform, "init with this level's elementary FFDs prepended")
      .output("warped", &FfdLevelOut::warped, "moving through the transform, on the working grid (the fixed extent at working_spacing_mm)")
      .output("stats", &FfdLevelOut::stats, "per cycle energy, lower bound, metric; metric before/after, min Jacobian, folds")
      .param("spacing_mm", &FfdLevelParams::spacing_mm, "mm", in_range(0.5, 1000.0), "control-point spacing")
      .param("labels", &FfdLevelParams::labels, "", in_range(1, 20), "n: displacement steps per axis direction (6n+1 labels)")
      .param("cycles", &FfdLevelParams::cycles, "", in_range(1, 50), "elementary FFDs composed in this level")
      .param("label_factor", &FfdLevelParams::label_factor, "", in_range(0.05, 1.0), "label range multiplier per cycle")
      .param("max_displacement", &FfdLevelParams::max_displacement, "", in_range(0.01, 0.403),
             "first cycle's label range as a fraction of the spacing (below 1/2.48: each FFD is diffeomorphic)")
      .param("lambda", &FfdLevelParams::lambda, "", at_least(0.0), "smoothness weight on |u_p - u_q|^2 / spacing^2")
      .choice("metric", &FfdLevelParams::metric, {"sad", "ssd", "ncc", "nmi", "mi"},
              "data cost per control-point cell; mi: pointwise MI under the level's global joint histogram")
      .choice("solver", &FfdLevelParams::solver, {"trws", "tree"}, "TRW-S on the grid, or exact DP on its spanning tree")
      .param("support", &FfdLevelParams::support, "", in_range(0.5, 2.0),
             "half-width of each control point's data window in spacings, B-spline weighted (0.5: its cell)")
      .param("working_spacing_mm", &FfdLevelParams::working_spacing_mm, "mm", in_range(0.0, 100.0),
             "voxel size of the data cost, at least the fixed image's; 0 = spacing_mm / 5 (spacing_mm / 10 for nmi)")
      .param("smoothing_mm", &FfdLevelParams::smoothing_mm, "mm", in_range(0.0, 100.0),
             "scale the images are anti-aliased to before the data cost (Gaussian sigma = sqrt(smoothing^2 - voxel^2) / 2); "
             "0 = working_spacing_mm. Above it, trilinear interpolation of the working images adds little blur to what the "
             "smoothing gives, so the data cost does not favour shifts by whole working voxels")
      .param("solver_iterations", &FfdLevelParams::solver_iterations, "", in_range(1, 1000), "TRW-S iterations at most (each a forward and a backward pass)")
      .param("refine_iterations", &FfdLevelParams::refine_iterations, "", in_range(0, 1000),
             "after the cycles, L-BFGS-B iterations of one more elementary FFD with continuous coefficients on the same "
             "energy (sad, ssd; 0: none)")
      .param("refine_samples", &FfdLevelParams::refine_samples, "", in_range(std::int64_t{1000}, std::int64_t{100000000}),
             "random working-grid points (in the mask) of the refinement's data term")
      .run(&ffd_level_run);
}

}  // namespace mf::nodes::registration
