#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "nodes/image/interpolate.h"
#include "nodes/register/data_cost.h"
#include "nodes/register/labels.h"
#include "nodes/types/bspline.h"

using namespace mf;
using namespace mf::nodes::registration;

namespace {

double basis(double x) {
  x = std::abs(x);
  return x >= 2 ? 0 : x >= 1 ? std::pow(2 - x, 3) / 6 : 2.0 / 3 - x * x + x * x * x / 2;
}

// The definition in data_cost.h, voxel by voxel: the B-spline weighted mean of cost(fixed, warped(x + d)),
// the warped image clamped to its border, over the voxels within `support` spacings of control point p and
// in the mask; zero for a window of fewer than 8 voxels.
template <class Cost>
double brute_force_cost(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice, std::int64_t p,
                        const std::array<float, 3>& d, double support, const Cost& cost) {
  const ImageSampler sampler(warped, Interpolation::Linear);
  const auto& g = fixed.grid;
  const std::array<double, 3> c{double(p % lattice.dims[0]), double((p / lattice.dims[0]) % lattice.dims[1]),
                                double(p / (lattice.dims[0] * lattice.dims[1]))};
  double sum = 0, sum_w = 0;
  int n = 0;
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i) {
        const auto x = g.to_world({double(i), double(j), double(k)});
        const auto t = lattice.to_index(x);
        double w = 1;
        for (int a = 0; a < 3; ++a) {
          const double off = t[a] - c[a];
          w *= (off < -support || off >= support) ? 0 : basis(off);
        }
        if (w == 0 || (mask && !(mask->data[g.index(i, j, k)] > 0.5f))) continue;
        auto q = g.to_index({x[0] + d[0], x[1] + d[1], x[2] + d[2]});
        for (int a = 0; a < 3; ++a) q[a] = std::clamp(q[a], 0.0, double(g.dims[a] - 1));
        sum += w * cost(fixed.data[g.index(i, j, k)], sampler.at_index(q, 0.0f));
        sum_w += w;
        ++n;
      }
  return n < 8 ? 0.0 : sum / sum_w;
}

}  // namespace

TEST_CASE("data costs equal the weighted SAD, SSD and pointwise MI computed voxel by voxel, inside, at the border, in a mask", "[register][data_cost]") {
  Grid g;
  g.dims = {24, 20, 18};
  g.spacing = {1.5, 1.5, 2.0};
  g.origin = {-10, 4, 7};
  Image fixed(g), warped(g), mask(g);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 100);
  for (auto& v : fixed.data) v = u(rng);
  for (auto& v : warped.data) v = u(rng);
  // A ball off centre: some windows whole, some cut, some with fewer than 8 voxels or none.
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i)
        mask.data[g.index(i, j, k)] = std::hypot(i - 15.0, j - 8.0, k - 10.0) < 8 ? 1.0f : 0.0f;
  // The lattice as the registration builds it (the grid's orientation: the separable sums), and turned by
  // 0.2 rad about z (the window-by-window path).
  Grid turned = covering_lattice(g, 8.0);
  const double c = std::cos(0.2), s = std::sin(0.2);
  turned.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  const Grid lattices[2] = {covering_lattice(g, 8.0), turned};
  for (int t = 0; t < 2; ++t) {
    const Grid& lattice = lattices[t];
    const auto labels = axis_labels(lattice, 3, {2.7, 2.7, 3.1});
    for (const Image* m : std::array<const Image*, 2>{nullptr, &mask})
      for (const std::string metric : {"sad", "ssd", "pmi"})
        for (double support : {0.5, 1.0}) {
          const PmiTable pmi(fixed, warped, m);
          const bool sad = metric == "sad";
          const auto unary = data_cost(fixed, warped, m, lattice, labels, sad ? Metric::Sad : Metric::Ssd, support,
                                       metric == "pmi" ? &pmi : nullptr);
          auto cost = [&](float f, float w) -> double {
            if (metric == "pmi") return pmi(f, w);
            return sad ? std::abs(double(f) - w) : (double(f) - w) * (double(f) - w);
          };
          const int nl = static_cast<int>(labels.size());
          // Every third control point: border ones read the replicated border, interior ones the image itself.
          for (std::int64_t p = 0; p < lattice.voxel_count(); p += 3)
            for (int l = 0; l < nl; l += 2) {
              INFO("turned " << t << " mask " << (m != nullptr) << " metric " << metric
                             << " support " << support << " point " << p << " label " << l);
              const double want = brute_force_cost(fixed, warped, m, lattice, p, labels[l], support, cost);
              CHECK(unary[p * nl + l] == Approx(want).epsilon(1e-4).margin(metric == "ssd" ? 1e-2 : 1e-4));
            }
        }
  }
}
