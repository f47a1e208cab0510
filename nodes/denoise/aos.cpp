#include "nodes/denoise/aos.h"

#include <algorithm>
#include <vector>

#include "framework/context.h"

namespace mf::nodes::denoise {

namespace {

// Lines along x: one contiguous row at a time. The system of line l = 0..L-1 is
// -w_{l-1} x_{l-1} + (1 + w_{l-1} + w_l) x_l - w_l x_{l+1} = r_l, w_l = m (g_l + g_{l+1}) / 2, w_{-1} = w_{L-1} = 0.
void solve_rows(const float* I, const float* g, float* O, std::int64_t nx, std::int64_t rows, float m, float scale,
                bool accumulate) {
  parallel_for(0, rows, 16, [&](std::int64_t lo, std::int64_t hi) {
    std::vector<float> cp(nx), dp(nx);
    for (std::int64_t r = lo; r < hi; ++r) {
      const float *in = I + r * nx, *gr = g + r * nx;
      float* out = O + r * nx;
      float w_prev = 0, c_prev = 0, d_prev = 0;
      for (std::int64_t l = 0; l < nx; ++l) {
        const float w = l + 1 < nx ? 0.5f * m * (gr[l] + gr[l + 1]) : 0.0f;
        const float den = 1 + w_prev + w + w_prev * c_prev;
        cp[l] = c_prev = -w / den;
        dp[l] = d_prev = (in[l] + w_prev * d_prev) / den;
        w_prev = w;
      }
      for (std::int64_t l = nx - 2; l >= 0; --l) dp[l] -= cp[l] * dp[l + 1];
      if (accumulate)
        for (std::int64_t l = 0; l < nx; ++l) out[l] += scale * dp[l];
      else
        for (std::int64_t l = 0; l < nx; ++l) out[l] = scale * dp[l];
    }
  });
}

// Lines along y (stride nx) or z (stride nx ny), `width` adjacent x at a time: line element l of batch column i
// is at base + i + l * stride, so every inner loop runs over contiguous, independent lines and vectorises.
void solve_batched(const float* I, const float* g, float* O, std::int64_t nx, std::int64_t length, std::int64_t stride,
                   std::int64_t outer, std::int64_t outer_stride, float m, float scale, bool accumulate) {
  constexpr std::int64_t kWidth = 64;
  const std::int64_t chunks = (nx + kWidth - 1) / kWidth;
  parallel_for(0, outer * chunks, 1, [&](std::int64_t lo, std::int64_t hi) {
    std::vector<float> cp(length * kWidth), dp(length * kWidth), w_prev(kWidth);
    const std::vector<float> zeros(kWidth, 0.0f);  // the eliminated row before a line's start
    for (std::int64_t task = lo; task < hi; ++task) {
      const std::int64_t i0 = (task % chunks) * kWidth, width = std::min(kWidth, nx - i0);
      const std::int64_t base = (task / chunks) * outer_stride + i0;
      std::fill(w_prev.begin(), w_prev.end(), 0.0f);
      for (std::int64_t l = 0; l < length; ++l) {
        const float* __restrict in = I + base + l * stride;
        const float* __restrict g0 = g + base + l * stride;
        const float* __restrict g1 = l + 1 < length ? g0 + stride : g0;
        const float wl = l + 1 < length ? 0.5f * m : 0.0f;
        float* __restrict c = cp.data() + l * kWidth;
        float* __restrict d = dp.data() + l * kWidth;
        const float* __restrict cprev = l > 0 ? c - kWidth : zeros.data();
        const float* __restrict dprev = l > 0 ? d - kWidth : zeros.data();
        float* __restrict wp = w_prev.data();
        for (std::int64_t i = 0; i < width; ++i) {
          const float w = wl * (g0[i] + g1[i]);
          const float inv = 1 / (1 + wp[i] + w + wp[i] * cprev[i]);
          c[i] = -w * inv;
          d[i] = (in[i] + wp[i] * dprev[i]) * inv;
          wp[i] = w;
        }
      }
      for (std::int64_t l = length - 2; l >= 0; --l) {
        float* __restrict d = dp.data() + l * kWidth;
        const float* __restrict c = cp.data() + l * kWidth;
        const float* __restrict dn = d + kWidth;
        for (std::int64_t i = 0; i < width; ++i) d[i] -= c[i] * dn[i];
      }
      for (std::int64_t l = 0; l < length; ++l) {
        float* __restrict out = O + base + l * stride;
        const float* __restrict d = dp.data() + l * kWidth;
        if (accumulate)
          for (std::int64_t i = 0; i < width; ++i) out[i] += scale * d[i];
        else
          for (std::int64_t i = 0; i < width; ++i) out[i] = scale * d[i];
      }
    }
  });
}

}  // namespace

void aos_step(const float* I, const float* g, float* O, const Grid& grid, double h) {
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  int active = 0;
  for (int a = 0; a < 3; ++a) active += grid.dims[a] > 1;
  if (active == 0) {
    std::copy(I, I + grid.voxel_count(), O);
    return;
  }
  const float scale = 1.0f / static_cast<float>(active);
  auto weight = [&](int a) { return static_cast<float>(active * h / (grid.spacing[a] * grid.spacing[a])); };
  bool accumulate = false;
  if (nx > 1) {
    solve_rows(I, g, O, nx, ny * nz, weight(0), scale, accumulate);
    accumulate = true;
  }
  if (ny > 1) {
    solve_batched(I, g, O, nx, ny, nx, nz, nx * ny, weight(1), scale, accumulate);
    accumulate = true;
  }
  if (nz > 1) solve_batched(I, g, O, nx, nz, nx * ny, ny, nx, weight(2), scale, accumulate);
}

}  // namespace mf::nodes::denoise
