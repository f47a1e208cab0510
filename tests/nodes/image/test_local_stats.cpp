// nodes/image/local_stats.cpp: box sums, ordered sums and the histogram mode against brute force and known answers.
#include "nodes/image/local_stats.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

using namespace mf::nodes::image;

TEST_CASE("box sums equal brute-force clipped window sums in 2D and 3D", "[local_stats]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0, 10);
  for (const Dims d : {Dims{7, 5, 1}, Dims{6, 5, 4}, Dims{1, 9, 3}}) {
    for (int r : {1, 2}) {
      std::vector<float> v(static_cast<std::size_t>(d[0] * d[1] * d[2]));
      for (auto& x : v) x = uni(rng);
      const auto s = box_sum(v, d, r);
      const auto c = box_count(d, r);
      for (std::int64_t k = 0; k < d[2]; ++k)
        for (std::int64_t j = 0; j < d[1]; ++j)
          for (std::int64_t i = 0; i < d[0]; ++i) {
            double sum = 0;
            int n = 0;
            for (std::int64_t kk = k - r; kk <= k + r; ++kk)
              for (std::int64_t jj = j - r; jj <= j + r; ++jj)
                for (std::int64_t ii = i - r; ii <= i + r; ++ii) {
                  if (ii < 0 || jj < 0 || kk < 0 || ii >= d[0] || jj >= d[1] || kk >= d[2]) continue;
                  sum += v[ii + d[0] * (jj + d[1] * kk)];
                  ++n;
                }
            const std::int64_t idx = i + d[0] * (j + d[1] * k);
            CHECK(s[idx] == Approx(sum).epsilon(1e-5));
            CHECK(c[idx] == n);
          }
    }
  }
}

TEST_CASE("ordered sums do not depend on how the work is split", "[local_stats]") {
  std::vector<double> v(100003);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1.0 / (1.0 + double(i));
  auto body = [&](std::int64_t lo, std::int64_t hi) {
    double s = 0;
    for (std::int64_t i = lo; i < hi; ++i) s += v[i];
    return s;
  };
  const double a = ordered_sum(static_cast<std::int64_t>(v.size()), 1000, body);
  for (int rep = 0; rep < 5; ++rep) CHECK(ordered_sum(static_cast<std::int64_t>(v.size()), 1000, body) == a);
}

namespace {

// Evenly spaced quantiles of the Laplace distribution with its mode at 30 and scale 1: a sharp peak.
std::vector<float> laplace(std::size_t n) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    v[i] = static_cast<float>(u < 0.5 ? 30 + std::log(2 * u) : 30 - std::log(2 * (1 - u)));
  }
  return v;
}

}  // namespace

TEST_CASE("the histogram mode finds the peak of a distribution", "[local_stats]") {
  CHECK(histogram_mode(laplace(200000)) == Approx(30).margin(0.02));
}

TEST_CASE("exact zeros, a zero-filled background, are left out of the histogram mode", "[local_stats]") {
  std::vector<float> v = laplace(200000);
  v.resize(500000, 0.0f);
  CHECK(histogram_mode(v) == Approx(30).margin(0.02));
  CHECK(histogram_mode(std::vector<float>(100, 0.0f)) == 0.0);
}
