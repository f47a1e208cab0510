#include "nodes/register/ffd_refine.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <unordered_set>

#include "framework/context.h"
#include "nodes/image/interpolate.h"
#include "nodes/types/ffd_minimise.h"

namespace mf::nodes::registration {

namespace {

// One data sample: its world point, the fixed value there, and its cubic B-spline support on the lattice
// (the flat index of the first of its 4 x 4 x 4 control points and the 4 weights per axis).
struct Sample {
  std::array<double, 3> x;
  float fixed;
  std::int64_t first;
  std::array<std::array<double, 4>, 3> w;
  std::int64_t order;  ///< the working-grid voxel it lies in
};

std::vector<Sample> draw_samples(const Image& fixed, const Image* mask, const Grid& lattice, const RefineOptions& o) {
  const Grid& g = fixed.grid;
  const ImageSampler fixed_cubic(fixed, Interpolation::Cubic);
  const IndexMap to_lattice(lattice);
  std::mt19937_64 rng(o.seed);
  std::array<std::uniform_real_distribution<double>, 3> along;
  for (int a = 0; a < 3; ++a) along[a] = std::uniform_real_distribution<double>(0.0, static_cast<double>(g.dims[a] - 1));
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(o.samples));
  // A bounded number of draws, so that a thin mask cannot loop for ever (it gets fewer samples instead).
  for (std::int64_t draw = 0; draw < 50 * o.samples && static_cast<std::int64_t>(out.size()) < o.samples; ++draw) {
    const std::array<double, 3> ijk{along[0](rng), along[1](rng), along[2](rng)};
    if (mask) {
      const auto v = g.index(std::llround(ijk[0]), std::llround(ijk[1]), std::llround(ijk[2]));
      if (!(mask->data[static_cast<std::size_t>(v)] > 0.5f)) continue;
    }
    Sample s;
    s.x = g.to_world(ijk);
    const auto t = to_lattice(s.x);
    std::array<std::int64_t, 3> first;
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(t[a]);
      first[a] = static_cast<std::int64_t>(f) - 1;
      s.w[a] = bspline_weights(t[a] - f);
      inside = inside && first[a] >= 0 && first[a] + 3 < lattice.dims[a];
    }
    if (!inside) continue;  // covering_lattice reaches beyond the image, so this is for flat axes only
    s.first = first[0] + lattice.dims[0] * (first[1] + lattice.dims[1] * first[2]);
    s.fixed = fixed_cubic.at_index(ijk, 0.0f);
    s.order = g.index(static_cast<std::int64_t>(ijk[0]), static_cast<std::int64_t>(ijk[1]), static_cast<std::int64_t>(ijk[2]));
    out.push_back(s);
  }
  // In raster order: consecutive samples then read neighbouring image rows and control points (in the order
  // drawn, nearly every sample missed the cache: the 256x256x160 phantom's ffd2 refinement took 3x as long).
  std::stable_sort(out.begin(), out.end(), [](const Sample& a, const Sample& b) { return a.order < b.order; });
  return out;
}

// The level's energy over continuous coefficients; remembers the best point it has evaluated (L-BFGS-B's
// line search may give up after a worse trial).
class Energy {
 public:
  Energy(const std::vector<Sample>& samples, const ImageSampler& warped, const Grid& lattice, const MrfGraph& graph,
         const std::vector<float>& edge_weight, const std::vector<std::array<float, 3>>& node_offset, double data_scale,
         Metric metric, double epsilon)
      : samples_(samples), warped_(warped), dims_(lattice.dims), graph_(graph), edge_weight_(edge_weight),
        node_offset_(node_offset), data_scale_(data_scale), metric_(metric), epsilon_(epsilon) {}

  double operator()(const Eigen::VectorXd& c, Eigen::VectorXd& gradient) {
    const auto n = static_cast<std::int64_t>(samples_.size());
    const std::int64_t sy = dims_[0], sz = dims_[0] * dims_[1];
    // Fixed chunks, each with its own gradient, summed in order: the same result on any number of threads.
    constexpr int kChunks = 8;
    partial_.resize(kChunks);
    std::array<double, kChunks> cost{};
    parallel_for(0, kChunks, 1, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t chunk = lo; chunk < hi; ++chunk) {
        Eigen::VectorXd& g = partial_[chunk];
        g.setZero(c.size());
        double sum = 0;
        for (std::int64_t i = n * chunk / kChunks; i < n * (chunk + 1) / kChunks; ++i) {
          const Sample& s = samples_[i];
          std::array<double, 3> y = s.x;
          for (int k = 0; k < 4; ++k)
            for (int j = 0; j < 4; ++j) {
              const double wjk = s.w[1][j] * s.w[2][k];
              const double* row = c.data() + 3 * (s.first + j * sy + k * sz);
              for (int i4 = 0; i4 < 4; ++i4) {
                const double w = wjk * s.w[0][i4];
                y[0] += w * row[3 * i4], y[1] += w * row[3 * i4 + 1], y[2] += w * row[3 * i4 + 2];
              }
            }
          float m;
          std::array<double, 3> dm;
          if (!warped_.value_and_gradient(y, m, dm)) continue;  // beyond the working grid: no data
          const double r = static_cast<double>(m) - s.fixed;
          double drho;
          if (metric_ == Metric::Ssd) {
            sum += r * r;
            drho = 2 * r;
          } else {
            const double root = std::sqrt(r * r + epsilon_ * epsilon_);
            sum += root - epsilon_;
            drho = r / root;
          }
          for (int k = 0; k < 4; ++k)
            for (int j = 0; j < 4; ++j) {
              const double wjk = s.w[1][j] * s.w[2][k];
              double* row = g.data() + 3 * (s.first + j * sy + k * sz);
              for (int i4 = 0; i4 < 4; ++i4) {
                const double w = wjk * s.w[0][i4] * drho;
                row[3 * i4] += w * dm[0], row[3 * i4 + 1] += w * dm[1], row[3 * i4 + 2] += w * dm[2];
              }
            }
        }
        cost[chunk] = sum;
      }
    });
    const double scale = data_scale_ / static_cast<double>(std::max<std::int64_t>(n, 1));
    double energy = 0;
    gradient.setZero(c.size());
    for (int chunk = 0; chunk < kChunks; ++chunk) energy += cost[chunk], gradient += partial_[chunk];
    energy *= scale;
    gradient *= scale;
    // The smoothness term on total displacements, as the labelling's pairwise term.
    for (std::size_t e = 0; e < graph_.edges.size(); ++e) {
      const auto [p, q] = graph_.edges[e];
      for (int a = 0; a < 3; ++a) {
        const double d = (node_offset_[p][a] + c[3 * p + a]) - (node_offset_[q][a] + c[3 * q + a]);
        energy += edge_weight_[e] * d * d;
        gradient[3 * p + a] += 2 * edge_weight_[e] * d;
        gradient[3 * q + a] -= 2 * edge_weight_[e] * d;
      }
    }
    if (energy < best_energy_) best_energy_ = energy, best_ = c;
    ++evaluations_;
    return energy;
  }

  double best_energy() const { return best_energy_; }
  const Eigen::VectorXd& best() const { return best_; }
  int evaluations() const { return evaluations_; }

 private:
  const std::vector<Sample>& samples_;
  const ImageSampler& warped_;
  std::array<std::int64_t, 3> dims_;
  const MrfGraph& graph_;
  const std::vector<float>& edge_weight_;
  const std::vector<std::array<float, 3>>& node_offset_;
  double data_scale_;
  Metric metric_;
  double epsilon_;
  std::vector<Eigen::VectorXd> partial_;
  double best_energy_ = HUGE_VAL;
  int evaluations_ = 0;
  Eigen::VectorXd best_;
};

}  // namespace

RefineResult refine_elementary(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                               const MrfGraph& graph, const std::vector<float>& edge_weight,
                               const std::vector<std::array<float, 3>>& node_offset, const RefineOptions& options) {
  if (options.metric != Metric::Sad && options.metric != Metric::Ssd)
    throw std::invalid_argument("refine_elementary: metric must be sad or ssd");
  RefineResult result;
  result.ffd = std::make_shared<BSplineField>(lattice);
  const auto samples = draw_samples(fixed, mask, lattice, options);
  if (samples.empty()) return result;

  // K: the control points whose cell holds a sample (the MRF sums one window mean per such point).
  const IndexMap to_lattice(lattice);
  std::unordered_set<std::int64_t> cells;
  for (const auto& s : samples) {
    const auto t = to_lattice(s.x);
    cells.insert(lattice.index(std::llround(t[0]), std::llround(t[1]), std::llround(t[2])));
  }
  // Charbonnier's epsilon: half a percent of the fixed image's range, so the smoothed SAD is |r| beyond
  // the noise and quadratic (differentiable) near 0.
  const auto [lo, hi] = std::minmax_element(fixed.data.begin(), fixed.data.end());
  const double epsilon = std::max(1e-6, 0.005 * static_cast<double>(*hi - *lo));
  const ImageSampler warped_cubic(warped, Interpolation::Cubic);
  Energy energy(samples, warped_cubic, lattice, graph, edge_weight, node_offset, static_cast<double>(cells.size()),
                options.metric, epsilon);

  const auto m = minimise_bounded_ffd(energy, lattice, options.bound_fraction, options.iterations, 1e-8);
  result.energy_before = m.energy_before;
  result.iterations = m.iterations;
  result.energy_after = energy.best_energy();
  result.evaluations = energy.evaluations();
  result.ffd->coefficients.assign(energy.best().data(), energy.best().data() + energy.best().size());
  return result;
}

}  // namespace mf::nodes::registration
