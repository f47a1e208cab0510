#include "nodes/image/local_stats.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"

namespace mf::nodes::image {

namespace {

// Per-axis count of in-image voxels in [i - r, i + r].
inline std::int64_t clipped(std::int64_t i, std::int64_t n, int r) {
  return std::min<std::int64_t>(i + r, n - 1) - std::max<std::int64_t>(i - r, 0) + 1;
}

}  // namespace

std::vector<float> box_sum(const std::vector<float>& in, const Dims& d, int r) {
  const std::int64_t nx = d[0], ny = d[1], nz = d[2];
  std::vector<float> a(in.size()), b(in.size());
  // x: a running sum in double along each contiguous row (exact enough and O(1) per voxel).
  parallel_for(0, ny * nz, 64, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const float* s = in.data() + row * nx;
      float* o = a.data() + row * nx;
      if (nx == 1 || r == 0) {
        std::copy(s, s + nx, o);
        continue;
      }
      double acc = 0;
      for (std::int64_t i = 0; i <= std::min<std::int64_t>(r, nx - 1); ++i) acc += s[i];
      o[0] = static_cast<float>(acc);
      for (std::int64_t i = 1; i < nx; ++i) {
        if (i + r < nx) acc += s[i + r];
        if (i - r - 1 >= 0) acc -= s[i - r - 1];
        o[i] = static_cast<float>(acc);
      }
    }
  });
  // y then z: whole rows added together, vectorised over x and cache-friendly.
  auto rows_axis = [&](const std::vector<float>& src, std::vector<float>& dst, int axis) {
    const std::int64_t n = d[axis];
    if (n == 1 || r == 0) {
      dst = src;
      return;
    }
    const std::int64_t stride = axis == 1 ? nx : nx * ny;
    const std::int64_t outer = axis == 1 ? nz : ny;  // the other row axis
    parallel_for(0, n * outer, 16, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t t = lo; t < hi; ++t) {
        const std::int64_t c = t % n, o = t / n;
        const std::int64_t base = axis == 1 ? o * nx * ny : o * nx;
        float* out = dst.data() + base + c * stride;
        const std::int64_t c0 = std::max<std::int64_t>(c - r, 0), c1 = std::min<std::int64_t>(c + r, n - 1);
        const float* first = src.data() + base + c0 * stride;
        std::copy(first, first + nx, out);
        for (std::int64_t cc = c0 + 1; cc <= c1; ++cc) {
          const float* s = src.data() + base + cc * stride;
          for (std::int64_t i = 0; i < nx; ++i) out[i] += s[i];
        }
      }
    });
  };
  rows_axis(a, b, 1);
  rows_axis(b, a, 2);
  return a;
}

std::vector<float> box_count(const Dims& d, int r) {
  std::vector<float> c(static_cast<std::size_t>(d[0] * d[1] * d[2]));
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j) {
      const std::int64_t cyz = clipped(j, d[1], r) * clipped(k, d[2], r);
      float* o = c.data() + d[0] * (j + d[1] * k);
      for (std::int64_t i = 0; i < d[0]; ++i) o[i] = static_cast<float>(clipped(i, d[0], r) * cyz);
    }
  return c;
}

std::vector<float> box_mean(const std::vector<float>& in, const Dims& d, int r) {
  std::vector<float> s = box_sum(in, d, r);
  const std::vector<float> c = box_count(d, r);
  for (std::size_t v = 0; v < s.size(); ++v) s[v] /= c[v];
  return s;
}

double ordered_sum(std::int64_t n, std::int64_t block, const std::function<double(std::int64_t, std::int64_t)>& body) {
  if (n <= 0) return 0.0;
  block = std::max<std::int64_t>(block, 1);
  const std::int64_t blocks = (n + block - 1) / block;
  std::vector<double> part(static_cast<std::size_t>(blocks), 0.0);
  parallel_for(0, blocks, 1, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t b = lo; b < hi; ++b) part[b] = body(b * block, std::min(n, (b + 1) * block));
  });
  double total = 0;
  for (double p : part) total += p;
  return total;
}

std::vector<double> ordered_sums(std::int64_t n, std::int64_t block, int width,
                                 const std::function<void(std::int64_t, std::int64_t, double*)>& body) {
  std::vector<double> total(static_cast<std::size_t>(width), 0.0);
  if (n <= 0) return total;
  block = std::max<std::int64_t>(block, 1);
  const std::int64_t blocks = (n + block - 1) / block;
  std::vector<double> part(static_cast<std::size_t>(blocks * width), 0.0);
  parallel_for(0, blocks, 1, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t b = lo; b < hi; ++b) body(b * block, std::min(n, (b + 1) * block), part.data() + b * width);
  });
  for (std::int64_t b = 0; b < blocks; ++b)
    for (int w = 0; w < width; ++w) total[w] += part[b * width + w];
  return total;
}

float quantile(const std::vector<float>& values, double q, std::size_t max_samples) {
  if (values.empty()) return 0.0f;
  const std::size_t step = std::max<std::size_t>(1, values.size() / std::max<std::size_t>(max_samples, 1));
  std::vector<float> s;
  s.reserve(values.size() / step + 1);
  for (std::size_t v = 0; v < values.size(); v += step) s.push_back(values[v]);
  const auto rank = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(s.size() - 1) + 0.5);
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(rank), s.end());
  return s[rank];
}

double histogram_mode(const std::vector<float>& values) {
  double lo = 0, hi = quantile(values, 0.99);
  if (!(hi > 0)) return 0.0;
  for (int level = 0; level < 2; ++level) {
    const int bins = level == 0 ? 1000 : 200;
    const double width = (hi - lo) / bins;
    std::vector<std::int64_t> h(static_cast<std::size_t>(bins), 0);
    for (float v : values)
      if (v > lo && v < hi) ++h[std::min(bins - 1, static_cast<int>((v - lo) / width))];
    const auto best = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
    if (level == 1) return lo + (best + 0.5) * width;
    lo = std::max(0.0, lo + (best - 10) * width);
    hi = lo + 21 * width;
  }
  return 0.0;
}

}  // namespace mf::nodes::image
