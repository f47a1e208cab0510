#include "nodes/register/affine.h"

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <cmath>
#include <random>

#include "nodes/image/interpolate.h"
#include "nodes/register/affine_model.h"
#include "nodes/register/lbfgs.h"
#include "nodes/register/metric.h"
#include "nodes/register/pyramid.h"

namespace mf::nodes::registration {

namespace {

struct Moments {
  std::array<double, 3> centre{0, 0, 0};
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< principal axes as columns, largest first
};

// Intensity-weighted centre and principal axes (weights: intensity above the image's minimum, so CT air
// and MR background weigh nothing).
Moments moments_of(const Image& img) {
  const auto [mn, mx] = std::minmax_element(img.data.begin(), img.data.end());
  const double lo = *mn;
  const Grid& g = img.grid;
  double w_sum = 0;
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i) {
        const double w = img.data[g.index(i, j, k)] - lo;
        if (w <= 0) continue;
        const auto x = g.to_world({double(i), double(j), double(k)});
        const Eigen::Vector3d v(x[0], x[1], x[2]);
        w_sum += w;
        s1 += w * v;
        s2 += w * v * v.transpose();
      }
  Moments m;
  if (w_sum <= 0) return m;
  const Eigen::Vector3d c = s1 / w_sum;
  m.centre = {c[0], c[1], c[2]};
  const Eigen::Matrix3d cov = s2 / w_sum - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  for (int a = 0; a < 3; ++a) m.axes.col(a) = eig.eigenvectors().col(2 - a);
  if (m.axes.determinant() < 0) m.axes.col(2) *= -1;
  return m;
}

// The rotation taking fixed's principal axes onto moving's, choosing among the 4 proper sign flips the one
// closest to the identity (principal axes have no direction of their own).
Eigen::Matrix3d principal_axes_rotation(const Moments& f, const Moments& m) {
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double best_trace = -1e9;
  for (int flips = 0; flips < 4; ++flips) {
    Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
    if (flips & 1) s(0, 0) = -1, s(2, 2) = -s(2, 2);
    if (flips & 2) s(1, 1) = -1, s(2, 2) = -s(2, 2);
    const Eigen::Matrix3d r = m.axes * s * f.axes.transpose();
    if (r.trace() > best_trace) best_trace = r.trace(), best = r;
  }
  return best;
}

// Fixed-image sample positions of one level: every voxel (inside the mask) or an evenly spread,
// seeded subset of `count`.
std::vector<std::array<double, 3>> draw_samples(const Image& level, const Image* mask, int count, unsigned seed) {
  const Grid& g = level.grid;
  std::unique_ptr<ImageSampler> mask_sampler;
  if (mask) mask_sampler = std::make_unique<ImageSampler>(*mask, Interpolation::Linear);
  // Two passes over the voxels (count the candidates, then take the picked ones) rather than a list of
  // every candidate's position: at full resolution that list alone is hundreds of MB.
  auto for_each_candidate = [&](auto&& visit) {
    for (std::int64_t k = 0; k < g.dims[2]; ++k)
      for (std::int64_t j = 0; j < g.dims[1]; ++j)
        for (std::int64_t i = 0; i < g.dims[0]; ++i) {
          const auto x = g.to_world({double(i), double(j), double(k)});
          if (mask_sampler && mask_sampler->at_world(x, 0) <= 0.5f) continue;
          if (!visit(x)) return;
        }
  };
  std::size_t candidates = 0;
  if (mask) for_each_candidate([&](const std::array<double, 3>&) { return ++candidates, true; });
  else candidates = static_cast<std::size_t>(g.voxel_count());
  std::vector<std::array<double, 3>> picked;
  if (candidates <= static_cast<std::size_t>(count)) {
    picked.reserve(candidates);
    for_each_candidate([&](const std::array<double, 3>& x) { return picked.push_back(x), true; });
    return picked;
  }
  // One candidate per stratum of candidates/count, jittered: non-decreasing ordinals, taken in one pass.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(0, 1);
  const double stride = static_cast<double>(candidates) / count;
  std::vector<std::size_t> ordinal(static_cast<std::size_t>(count));
  for (int s = 0; s < count; ++s) ordinal[s] = std::min(candidates - 1, static_cast<std::size_t>((s + jitter(rng)) * stride));
  picked.reserve(ordinal.size());
  std::size_t seen = 0;
  for_each_candidate([&](const std::array<double, 3>& x) {
    while (picked.size() < ordinal.size() && ordinal[picked.size()] == seen) picked.push_back(x);
    ++seen;
    return picked.size() < ordinal.size();
  });
  return picked;
}

// One level's cost and gradient: the moving image sampled at A x + b for every fixed sample.
class LevelProblem {
 public:
  LevelProblem(const Image& fixed, const Image& moving, std::vector<std::array<double, 3>> samples, Metric metric,
               const AffineModel& model, int bins)
      : moving_(moving, Interpolation::Cubic), points_(std::move(samples)), metric_(metric), model_(model) {
    fixed_values_.resize(points_.size());
    const ImageSampler fs(fixed, Interpolation::Linear);
    for (std::size_t i = 0; i < points_.size(); ++i) fixed_values_[i] = fs.at_world(points_[i], 0);
    const auto [fmn, fmx] = std::minmax_element(fixed_values_.begin(), fixed_values_.end());
    const auto [mmn, mmx] = std::minmax_element(moving.data.begin(), moving.data.end());
    range_ = {bins, *fmn, *fmx + 1e-6, *mmn, *mmx + 1e-6};
    mv_.resize(points_.size());
    grad_.resize(points_.size());
    valid_.resize(points_.size());
  }

  /// Cost at p; fills `gradient` (dC/dp) when given. `valid_fraction` = share of samples inside moving.
  double evaluate(const std::vector<double>& p, std::vector<double>* gradient, double& valid_fraction) {
    const auto a = model_.matrix(p);
    parallel_for(0, static_cast<std::int64_t>(points_.size()), 2048, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t i = lo; i < hi; ++i) {
        const auto& x = points_[i];
        const std::array<double, 3> y{a[0] * x[0] + a[1] * x[1] + a[2] * x[2] + a[3], a[4] * x[0] + a[5] * x[1] + a[6] * x[2] + a[7],
                                      a[8] * x[0] + a[9] * x[1] + a[10] * x[2] + a[11]};
        valid_[i] = moving_.value_and_gradient(y, mv_[i], grad_[i]);
      }
    });
    f_.clear(), m_.clear();
    for (std::size_t i = 0; i < points_.size(); ++i)
      if (valid_[i]) f_.push_back(fixed_values_[i]), m_.push_back(mv_[i]);
    valid_fraction = static_cast<double>(f_.size()) / static_cast<double>(points_.size());
    if (f_.empty()) return 0;
    const double cost = metric_cost(metric_, f_, m_, gradient ? &dcost_ : nullptr, range_);
    if (gradient) {
      // dC/dp_k = sum_i dC/dm_i grad M(y_i) . (dA/dp_k x_i + db/dp_k) = <dM/dp_k, S>, S = sum_i v_i [x_i; 1]^T.
      double s[12] = {};
      std::size_t v = 0;
      for (std::size_t i = 0; i < points_.size(); ++i) {
        if (!valid_[i]) continue;
        const double w = dcost_[v++];
        const auto& x = points_[i];
        for (int r = 0; r < 3; ++r) {
          const double g = w * grad_[i][r];
          s[4 * r] += g * x[0], s[4 * r + 1] += g * x[1], s[4 * r + 2] += g * x[2], s[4 * r + 3] += g;
        }
      }
      const auto d = model_.derivatives(p);
      gradient->assign(p.size(), 0.0);
      for (std::size_t k = 0; k < p.size(); ++k)
        for (int e = 0; e < 12; ++e) (*gradient)[k] += d[k][e] * s[e];
    }
    return cost;
  }

 private:
  ImageSampler moving_;
  std::vector<std::array<double, 3>> points_;
  std::vector<float> fixed_values_, mv_, f_, m_;
  std::vector<std::array<double, 3>> grad_;
  std::vector<char> valid_;
  std::vector<double> dcost_;
  Metric metric_;
  const AffineModel& model_;
  HistogramRange range_;
};

constexpr double kMinOverlap = 0.25;

void require_overlap(double valid_fraction) {
  if (valid_fraction < kMinOverlap)
    throw Error("the images do not overlap after initialisation: " + std::to_string(static_cast<int>(100 * valid_fraction)) +
                    "% of the fixed samples map inside the moving image",
                "check that both images are in world mm with correct orientations (`morphflow info`), or try init: "
                "centre_of_mass");
}

// L-BFGS in parameters scaled to ~mm (x_k = p_k / unit_k), so one step length suits them all.
int descend(LevelProblem& problem, std::vector<double>& p, const std::vector<double>& unit, double step, double min_step,
            int iterations, const Context& ctx) {
  std::vector<double> x(p.size()), pk(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) x[k] = p[k] / unit[k];
  const CostFunction cost = [&](const std::vector<double>& xs, std::vector<double>& g) {
    for (std::size_t k = 0; k < p.size(); ++k) pk[k] = xs[k] * unit[k];
    double valid = 1;
    const double c = problem.evaluate(pk, &g, valid);
    // A trial step of the line search that leaves the overlap is refused, not fatal: the search halves it.
    // (The level's start was checked by require_overlap.)
    if (valid < kMinOverlap) return std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < p.size(); ++k) g[k] *= unit[k];
    return c;
  };
  LbfgsOptions o;
  o.max_iterations = iterations;
  o.first_step = step;
  o.min_step = min_step;
  const int its = lbfgs_minimise(cost, x, o, [&] { ctx.check_cancelled(); });
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = x[k] * unit[k];
  return its;
}

}  // namespace

AffineOut affine_run(const AffineIn& in, const AffineParams& p, const Context& ctx) {
  const Image& fixed = *in.fixed;
  const Image& moving = *in.moving;
  const auto [mmn, mmx] = std::minmax_element(moving.data.begin(), moving.data.end());
  if (!(*mmx > *mmn)) throw Error("the moving image has no contrast (every voxel is " + std::to_string(*mmn) + ")",
                                  "check that the right file is connected to `moving`");
  if (in.fixed_mask && std::none_of(in.fixed_mask->data.begin(), in.fixed_mask->data.end(), [](float v) { return v > 0.5f; }))
    throw Error("the fixed mask is empty", "a mask voxel counts when its value is above 0.5; connect a mask of the fixed image's foreground");

  AffineModel model;
  model.kind = affine_kind_from_name(p.transform);
  // Each image's moments are one serial sum (their bits must not depend on the threads: the NMI affine is
  // sensitive to the last bits of its start), so the two images take one thread each.
  Moments fm, mm;
  if (p.init != "none") parallel_invoke([&] { fm = moments_of(fixed); }, [&] { mm = moments_of(moving); });
  else fm = moments_of(fixed);
  model.centre = fm.centre;
  std::vector<double> params(static_cast<std::size_t>(model.parameter_count()), 0.0);
  if (p.init != "none") {
    const std::array<double, 3> t{mm.centre[0] - fm.centre[0], mm.centre[1] - fm.centre[1], mm.centre[2] - fm.centre[2]};
    std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (p.init == "principal_axes") {
      const Eigen::Matrix3d rot = principal_axes_rotation(fm, mm);
      for (int e = 0; e < 9; ++e) r[e] = rot(e / 3, e % 3);
    }
    params = model.parameters_of(r, t);
  }

  const Metric metric = metric_from_name(p.metric);
  const auto fixed_levels = gaussian_pyramid(in.fixed, p.levels), moving_levels = gaussian_pyramid(in.moving, p.levels);
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, fixed.grid.spacing[a] * static_cast<double>(fixed.grid.dims[a]));
  const auto unit = model.unit_steps(std::max(1.0, extent / 2));
  auto stats = std::make_shared<Scalars>();
  int total_iterations = 0;
  double initial_cost = 0, final_cost = 0, valid = 1;
  for (int l = 0; l < p.levels; ++l) {
    const Image& fl = *fixed_levels[l];
    LevelProblem problem(fl, *moving_levels[l], draw_samples(fl, in.fixed_mask.get(), p.samples, 17u + l), metric, model,
                         p.histogram_bins);
    const double level_start = problem.evaluate(params, nullptr, valid);
    require_overlap(valid);
    const double spacing = *std::max_element(fl.grid.spacing.begin(), fl.grid.spacing.end());
    const int its = descend(problem, params, unit, p.step_mm > 0 ? p.step_mm : spacing, p.min_step_mm, p.iterations, ctx);
    total_iterations += its;
    stats->set("level" + std::to_string(l) + "_iterations", its);
    if (l == p.levels - 1) initial_cost = level_start, final_cost = problem.evaluate(params, nullptr, valid);
    ctx.progress(static_cast<double>(l + 1) / p.levels);
  }
  auto transform = Transform::affine(homogeneous(model.matrix(params)));
  transform->domain = fixed.grid;
  auto warped = std::make_shared<Image>(warp_image(moving, fixed.grid, *transform, Interpolation::Linear, 0.0f));
  stats->set("metric_initial", initial_cost).set("metric_final", final_cost).set("iterations", total_iterations)
      .set("valid_fraction", valid);
  return {transform, warped, stats};
}

NodeType affine_node() {
  return NodeSpec<AffineIn, AffineOut, AffineParams>("register.affine", 2)
      .doc("Rigid, similarity or affine registration of moving to fixed by L-BFGS gradient descent on a "
           "Gaussian pyramid (SAD, SSD, NCC or NMI); the transform maps fixed points to moving points.")
      .input("fixed", &AffineIn::fixed, "the atlas image (the transform's domain)")
      .input("moving", &AffineIn::moving, "the patient image")
      .optional_input("fixed_mask", &AffineIn::fixed_mask, "samples are drawn where this is above 0.5")
      .output("transform", &AffineOut::transform, "fixed -> moving world transform (one affine element)")
      .output("warped", &AffineOut::warped, "moving resampled on the fixed grid (linear)")
      .output("stats", &AffineOut::stats, "metric_initial, metric_final (finest level), iterations, valid_fraction")
      .choice("transform", &AffineParams::transform, {"rigid", "similarity", "affine"}, "degrees of freedom: 6, 7 or 12")
      .choice("metric", &AffineParams::metric, {"sad", "ssd", "ncc", "nmi"},
              "sad/ssd for one modality (match intensities first), ncc for linear intensity relations, nmi across modalities")
      .param("levels", &AffineParams::levels, "", in_range(1, 6), "pyramid levels, each halving the resolution")
      .param("iterations", &AffineParams::iterations, "", in_range(1, 100000), "gradient steps per level, at most")
      .param("samples", &AffineParams::samples, "", in_range(100, 100000000), "fixed-image samples per level")
      .choice("init", &AffineParams::init, {"centre_of_mass", "principal_axes", "none"},
              "start from aligned intensity centres (and principal axes), or from the identity")
      .param("histogram_bins", &AffineParams::histogram_bins, "", in_range(8, 512), "NMI joint histogram bins per axis")
      .param("step_mm", &AffineParams::step_mm, "mm", in_range(0.0, 100.0), "first step length; 0 = the level's voxel size")
      .param("min_step_mm", &AffineParams::min_step_mm, "mm", in_range(1e-6, 10.0), "a level ends when the step is below this")
      .run(&affine_run);
}

}  // namespace mf::nodes::registration
