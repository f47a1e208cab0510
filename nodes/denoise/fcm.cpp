#include "nodes/denoise/fcm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "nodes/denoise/format.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::Dims;
using image::box_count;
using image::box_sum;
using image::ordered_sums;
using image::quantile;

namespace {
constexpr int kMaxClasses = 32;
constexpr int kTile = 256;
}  // namespace

int distinct_values(const std::vector<float>& data, int limit) {
  std::vector<float> seen;
  for (float x : data) {
    if (std::find(seen.begin(), seen.end(), x) != seen.end()) continue;
    seen.push_back(x);
    if (static_cast<int>(seen.size()) >= limit) break;
  }
  return static_cast<int>(seen.size());
}

std::vector<double> spread_prototypes(const Image& image, int classes) {
  const double lo = quantile(image.data, 0.005), hi = quantile(image.data, 0.995);
  std::vector<double> v(static_cast<std::size_t>(std::max(classes, 1)));
  for (int i = 0; i < classes; ++i) v[i] = classes == 1 ? lo : lo + (hi - lo) * i / (classes - 1);
  return v;
}

FcmResult fcm_s(const Image& image, const std::vector<double>& initial, const FcmSettings& s, const Context& ctx) {
  const int c = static_cast<int>(initial.size());
  if (c < 2 || c > kMaxClasses)
    throw Error("fuzzy C-means needs 2 to " + std::to_string(kMaxClasses) + " classes, got " + std::to_string(c),
                "give 2 or more prototypes, e.g. prototypes: [0, 25, 50, 100, 150], or classes: 5");
  const auto [lo_it, hi_it] = std::minmax_element(image.data.begin(), image.data.end());
  if (image.data.empty() || *lo_it == *hi_it)
    throw Error("the image is constant (every voxel is " + fmt(image.data.empty() ? 0.0 : *lo_it, 6) + ")",
                "there is nothing to classify or denoise; check that the right image is connected");
  const int distinct = distinct_values(image.data, c);
  if (distinct < c)
    throw Error("the image has only " + std::to_string(distinct) + " distinct intensities, fewer than the " +
                    std::to_string(c) + " classes asked for",
                "ask for at most " + std::to_string(distinct) + " classes (classes or prototypes)");
  std::vector<double> v = initial;
  std::sort(v.begin(), v.end());
  for (int i = 1; i < c; ++i)
    if (v[i] == v[i - 1])
      throw Error("two initial prototypes are equal (" + fmt(v[i], 6) + ")", "give distinct prototypes");

  const Dims dims = image.grid.dims;
  const auto n = static_cast<std::int64_t>(image.data.size());
  // Neighbour mean m and mean square q, excluding the voxel itself.
  std::vector<float> sq(image.data.size());
  for (std::size_t k = 0; k < sq.size(); ++k) sq[k] = image.data[k] * image.data[k];
  std::vector<float> m = box_sum(image.data, dims, 1), q = box_sum(sq, dims, 1);
  const std::vector<float> count = box_count(dims, 1);
  for (std::size_t k = 0; k < m.size(); ++k) {
    const float nr = std::max(count[k] - 1.0f, 1.0f);
    m[k] = (m[k] - image.data[k]) / nr;
    q[k] = std::max((q[k] - sq[k]) / nr, m[k] * m[k]);
  }
  sq.clear();
  sq.shrink_to_fit();

  const double nu = s.nu;
  const double range = static_cast<double>(*hi_it) - *lo_it;
  const float tiny = static_cast<float>(1e-12 * range * range);
  FcmResult result;
  for (int it = 0; it < s.max_iterations; ++it) {
    float vf[kMaxClasses];
    for (int i = 0; i < c; ++i) vf[i] = static_cast<float>(v[i]);
    const float nuf = static_cast<float>(nu);
    // Sums per class: [0, c) numerators, [c, 2c) denominators.
    const std::vector<double> sums = ordered_sums(n, 1 << 14, 2 * c, [&](std::int64_t lo, std::int64_t hi, double* out) {
      // Tiles of kTile voxels, every per-class step a contiguous loop over the tile so that it vectorises.
      float inv[kMaxClasses][kTile], total[kTile], target[kTile];
      for (std::int64_t t0 = lo; t0 < hi; t0 += kTile) {
        const int len = static_cast<int>(std::min<std::int64_t>(kTile, hi - t0));
        const float* __restrict x = image.data.data() + t0;
        const float* __restrict mk = m.data() + t0;
        const float* __restrict qk = q.data() + t0;
        for (int t = 0; t < len; ++t) total[t] = 0, target[t] = x[t] + nuf * mk[t];
        for (int i = 0; i < c; ++i) {
          const float v = vf[i];
          float* __restrict w = inv[i];
          for (int t = 0; t < len; ++t) {
            const float d = (x[t] - v) * (x[t] - v) + nuf * (qk[t] - 2 * v * mk[t] + v * v);
            w[t] = 1.0f / std::max(d, tiny);
            total[t] += w[t];
          }
        }
        for (int t = 0; t < len; ++t) total[t] = 1.0f / total[t];
        for (int i = 0; i < c; ++i) {
          // Eight partial sums per class so that the reduction vectorises without reassociating one sum.
          float num[8] = {0, 0, 0, 0, 0, 0, 0, 0}, den[8] = {0, 0, 0, 0, 0, 0, 0, 0};
          int t = 0;
          for (; t + 8 <= len; t += 8)
            for (int l = 0; l < 8; ++l) {
              const float u = inv[i][t + l] * total[t + l], u2 = u * u;
              num[l] += u2 * target[t + l];
              den[l] += u2;
            }
          for (; t < len; ++t) {
            const float u = inv[i][t] * total[t], u2 = u * u;
            num[0] += u2 * target[t];
            den[0] += u2;
          }
          for (int l = 0; l < 8; ++l) out[i] += num[l], out[c + i] += den[l];
        }
      }
    });
    double moved = 0;
    for (int i = 0; i < c; ++i) {
      if (sums[c + i] <= 0) continue;  // an empty class keeps its centre
      const double nv = sums[i] / ((1 + nu) * sums[c + i]);
      moved = std::max(moved, std::abs(nv - v[i]));
      v[i] = nv;
    }
    result.iterations = it + 1;
    ctx.progress(static_cast<double>(it + 1) / s.max_iterations);
    ctx.check_cancelled();
    if (moved <= s.tolerance * range) {
      result.converged = true;
      break;
    }
  }
  std::sort(v.begin(), v.end());
  result.centres = v;
  // Hard labels: the largest membership is the smallest regularised distance d_ik.
  result.labels = Image(image.grid);
  parallel_for(0, n, 1 << 14, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t k = lo; k < hi; ++k) {
      const double x = image.data[k], mk = m[k], qk = q[k];
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int i = 0; i < c; ++i) {
        const double d = (x - v[i]) * (x - v[i]) + nu * (qk - 2 * v[i] * mk + v[i] * v[i]);
        if (d < best_d) best_d = d, best = i;
      }
      result.labels.data[k] = static_cast<float>(best);
    }
  });
  return result;
}

}  // namespace mf::nodes::denoise
