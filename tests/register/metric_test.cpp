#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "nodes/register/metric.h"

using namespace mf::nodes::registration;

TEST_CASE("sad, ssd and ncc match hand-computed values") {
  const std::vector<float> f{1, 2, 3, 4}, m{2, 2, 5, 3};
  CHECK(metric_cost(Metric::Sad, f, m, nullptr) == Approx((1 + 0 + 2 + 1) / 4.0));
  CHECK(metric_cost(Metric::Ssd, f, m, nullptr) == Approx((1 + 0 + 4 + 1) / 4.0));
  // f - 2.5 = (-1.5, -.5, .5, 1.5); m - 3 = (-1, -1, 2, 0): sfm = 1.5 + .5 + 1 = 3, sff = 5, smm = 6.
  CHECK(metric_cost(Metric::Ncc, f, m, nullptr) == Approx(-3 / std::sqrt(30.0)));
  CHECK(metric_cost(Metric::Ncc, f, std::vector<float>{3, 5, 7, 9}, nullptr) == Approx(-1));
}

TEST_CASE("nmi is near its maximum for an image against itself and near 1 for independent images") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 100);
  std::vector<float> a(20000), b(20000);
  for (auto& v : a) v = u(rng);
  for (auto& v : b) v = u(rng);
  HistogramRange r{16, 0, 100, 0, 100};
  // The Parzen window spreads each moving sample over 4 of the 16 bins, so self-NMI is below 2 (1.46).
  CHECK(metric_cost(Metric::Nmi, a, a, nullptr, r) < -1.4);
  CHECK(metric_cost(Metric::Nmi, a, b, nullptr, r) == Approx(-1).margin(0.02));
  // A monotone remapping (another modality) is as good as the image itself: 64 bins, hand-checked range.
  std::vector<float> c(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) c[i] = 100 - a[i];
  CHECK(metric_cost(Metric::Nmi, a, c, nullptr, r) == Approx(metric_cost(Metric::Nmi, a, a, nullptr, r)).epsilon(0.02));
}

TEST_CASE("every metric's derivative matches central differences") {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(10, 90);
  std::vector<float> f(300), m(300);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = u(rng), m[i] = 0.7f * f[i] + 0.3f * u(rng);
  HistogramRange r{16, 0, 100, 0, 100};
  for (Metric metric : {Metric::Ssd, Metric::Ncc, Metric::Nmi, Metric::Sad}) {
    std::vector<double> d;
    metric_cost(metric, f, m, &d, r);
    for (std::size_t i : {3u, 50u, 177u}) {
      auto mp = m, mm = m;
      const float h = 0.01f;
      mp[i] += h, mm[i] -= h;
      const double fd = (metric_cost(metric, f, mp, nullptr, r) - metric_cost(metric, f, mm, nullptr, r)) / (2.0 * h);
      INFO(metric_name(metric) << " sample " << i);
      CHECK(d[i] == Approx(fd).margin(1e-6 + 1e-3 * std::abs(fd)));
    }
  }
}
