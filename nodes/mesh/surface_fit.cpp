#include "nodes/mesh/surface_fit.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "nodes/types/bspline.h"
#include "nodes/types/ffd_minimise.h"

namespace mf::nodes::mesh {

namespace {

// A fitted node's cubic B-spline support on the lattice: the first control point per axis and the 4 weights
// per axis (the 64 weights are their products). Fixed for one FFD, since the node's start is.
struct Support {
  std::array<std::int64_t, 3> first;
  std::array<std::array<double, 4>, 3> w;
};

Support support_of(const IndexMap& map, const Point& x) {
  const auto t = map(x);
  Support s;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(t[a]);
    s.first[a] = static_cast<std::int64_t>(f) - 1;
    s.w[a] = bspline_weights(t[a] - f);
  }
  return s;
}

// Calls visit(coefficient offset of the control point, weight) for the support's control points inside
// the lattice (those beyond it are zero: the node is then near the lattice's edge).
template <class Visit>
void for_support(const Support& s, const std::array<std::int64_t, 3>& dims, Visit&& visit) {
  for (int k = 0; k < 4; ++k) {
    const auto z = s.first[2] + k;
    if (z < 0 || z >= dims[2]) continue;
    for (int j = 0; j < 4; ++j) {
      const auto y = s.first[1] + j;
      if (y < 0 || y >= dims[1]) continue;
      const double wyz = s.w[1][j] * s.w[2][k];
      for (int i = 0; i < 4; ++i) {
        const auto x = s.first[0] + i;
        if (x < 0 || x >= dims[0]) continue;
        visit(3 * (x + dims[0] * (y + dims[1] * z)), s.w[0][i] * wyz);
      }
    }
  }
}

// Mean smoothed point-to-surface distance of the fitted nodes moved by the coefficients c, and its
// gradient in c (d/dz sqrt(d^2 + eps^2) = (z - q) / sqrt(d^2 + eps^2), q the closest point: exact away
// from the surface's medial axis).
class Energy {
 public:
  Energy(const std::vector<Point>& starts, std::vector<const SurfaceLocator*> surfaces, std::vector<Support> supports,
         const Grid& lattice, const FfdFitOptions& options)
      : starts_(starts), surfaces_(std::move(surfaces)), supports_(std::move(supports)), dims_(lattice.dims),
        spacing_(lattice.spacing), epsilon_(options.epsilon_mm), smoothness_(options.smoothness),
        pull_(starts.size()), cost_(starts.size()) {}

  double operator()(const Eigen::VectorXd& c, Eigen::VectorXd& gradient) {
    const auto n = static_cast<std::int64_t>(starts_.size());
    parallel_for(0, n, 64, [&](std::int64_t lo, std::int64_t hi) {
      for (auto i = lo; i < hi; ++i) {
        Point z = starts_[i];
        for_support(supports_[i], dims_, [&](std::int64_t o, double w) {
          z[0] += w * c[o], z[1] += w * c[o + 1], z[2] += w * c[o + 2];
        });
        const auto hit = surfaces_[i]->nearest(z);
        const double smooth = std::sqrt(hit.distance * hit.distance + epsilon_ * epsilon_);
        cost_[i] = smooth - epsilon_;
        for (int r = 0; r < 3; ++r) pull_[i][r] = (z[r] - hit.point[r]) / smooth;
      }
    });
    gradient.setZero(c.size());
    double energy = 0;
    const double scale = 1.0 / static_cast<double>(std::max<std::int64_t>(n, 1));
    for (std::int64_t i = 0; i < n; ++i) {
      energy += cost_[i];
      for_support(supports_[i], dims_, [&](std::int64_t o, double w) {
        gradient[o] += scale * w * pull_[i][0], gradient[o + 1] += scale * w * pull_[i][1],
            gradient[o + 2] += scale * w * pull_[i][2];
      });
    }
    energy *= scale;
    energy += membrane(c, gradient, scale);
    if (energy < best_energy_) best_energy_ = energy, best_ = c;
    return energy;
  }

  // smoothness x scale x sum over lattice edges of |c_p - c_q|^2 / h_axis^2, and its gradient.
  double membrane(const Eigen::VectorXd& c, Eigen::VectorXd& gradient, double scale) const {
    if (smoothness_ <= 0) return 0;
    double sum = 0;
    const std::array<std::int64_t, 3> step = {3, 3 * dims_[0], 3 * dims_[0] * dims_[1]};
    for (std::int64_t z = 0; z < dims_[2]; ++z)
      for (std::int64_t y = 0; y < dims_[1]; ++y)
        for (std::int64_t x = 0; x < dims_[0]; ++x) {
          const std::int64_t o = 3 * (x + dims_[0] * (y + dims_[1] * z));
          const std::array<bool, 3> has = {x + 1 < dims_[0], y + 1 < dims_[1], z + 1 < dims_[2]};
          for (int a = 0; a < 3; ++a) {
            if (!has[a]) continue;
            const double w = smoothness_ * scale / (spacing_[a] * spacing_[a]);
            for (int r = 0; r < 3; ++r) {
              const double d = c[o + step[a] + r] - c[o + r];
              sum += w * d * d;
              gradient[o + step[a] + r] += 2 * w * d;
              gradient[o + r] -= 2 * w * d;
            }
          }
        }
    return sum;
  }

  // The best coefficients evaluated: L-BFGS-B's line search may stop (or throw) on a worse trial point.
  const Eigen::VectorXd& best() const { return best_; }
  double best_energy() const { return best_energy_; }

 private:
  const std::vector<Point>& starts_;
  std::vector<const SurfaceLocator*> surfaces_;
  std::vector<Support> supports_;
  std::array<std::int64_t, 3> dims_;
  std::array<double, 3> spacing_;
  double epsilon_, smoothness_;
  std::vector<Point> pull_;
  std::vector<double> cost_;
  Eigen::VectorXd best_;
  double best_energy_ = std::numeric_limits<double>::infinity();
};

}  // namespace

Grid box_lattice(const Point& lower, const Point& upper, double spacing_mm) {
  Grid box;
  for (int a = 0; a < 3; ++a) {
    box.dims[a] = 2;
    box.origin[a] = lower[a];
    box.spacing[a] = std::max(upper[a] - lower[a], 1e-6);
  }
  return covering_lattice(box, spacing_mm);
}

FfdFitResult fit_elementary_ffd(std::vector<Point>& points, const std::vector<FitTarget>& targets, const Grid& lattice,
                                const FfdFitOptions& options) {
  const IndexMap map(lattice);
  std::vector<Point> starts;
  std::vector<const SurfaceLocator*> surfaces;
  std::vector<Support> supports;
  for (const auto& target : targets)
    for (auto node : target.nodes) {
      starts.push_back(points[node]);
      surfaces.push_back(target.surface);
      supports.push_back(support_of(map, points[node]));
    }
  FfdFitResult result;
  if (starts.empty()) return result;

  const auto parameters = 3 * lattice.voxel_count();
  Energy energy(starts, std::move(surfaces), std::move(supports), lattice, options);
  const auto m = minimise_bounded_ffd(energy, lattice, options.bound_fraction, options.iterations, 1e-7);
  result.energy_before = m.energy_before;
  result.iterations = m.iterations;
  result.energy_after = energy.best_energy();

  BSplineField field(lattice);
  field.coefficients.assign(energy.best().data(), energy.best().data() + parameters);
  for (auto& p : points) {
    const auto u = field.displacement(map, p);
    for (int a = 0; a < 3; ++a) p[a] += u[a];
  }
  return result;
}

}  // namespace mf::nodes::mesh
