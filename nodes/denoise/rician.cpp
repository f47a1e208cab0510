#include "nodes/denoise/rician.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "framework/context.h"

namespace mf::nodes::denoise {

namespace {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform in (0, 1]: 53 random bits, never 0 (so log() is finite).
inline double unit(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 1.0) * 0x1.0p-53; }

}  // namespace

void normal_pair(std::uint64_t seed, std::uint64_t index, double& z1, double& z2) {
  const std::uint64_t key = splitmix64(seed ^ splitmix64(index));
  const double u1 = unit(splitmix64(key)), u2 = unit(splitmix64(key + 1));
  const double radius = std::sqrt(-2.0 * std::log(u1)), angle = 2.0 * std::numbers::pi * u2;
  z1 = radius * std::cos(angle);
  z2 = radius * std::sin(angle);
}

Image add_rician_noise(const Image& truth, double sigma, std::uint64_t seed, double phase_rad) {
  Image out(truth.grid);
  const double c = std::cos(phase_rad), s = std::sin(phase_rad);
  const auto n = static_cast<std::int64_t>(truth.data.size());
  parallel_for(0, n, 4096, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      double z1, z2;
      normal_pair(seed, static_cast<std::uint64_t>(v), z1, z2);
      const double a = truth.data[v];
      const double re = a * c + sigma * z1, im = a * s + sigma * z2;
      out.data[v] = static_cast<float>(std::sqrt(re * re + im * im));
    }
  });
  return out;
}

Image bias_correct(const Image& in, double sigma) {
  Image out(in.grid);
  const float two_s2 = static_cast<float>(2.0 * sigma * sigma);
  const auto n = static_cast<std::int64_t>(in.data.size());
  parallel_for(0, n, 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      const float x = in.data[v];
      out.data[v] = std::sqrt(std::max(x * x - two_s2, 0.0f));
    }
  });
  return out;
}

}  // namespace mf::nodes::denoise
