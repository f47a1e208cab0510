#include "nodes/filter/median.h"

#include <algorithm>
#include <cstdio>

namespace mf::nodes::filter {

namespace {

// Median of the n values p[q][i] (q < n, n odd) for i in [0, len), vectorised over i by forgetful
// selection (Paeth): keep n/2 + 2 candidates, repeatedly drop the current minimum and maximum (neither can
// be the median) and take in the next value; three remain, whose middle is the median.
void forgetful_median(const float* const* p, int n, std::int64_t len, float* __restrict out, std::vector<float>& work) {
  const int keep = n / 2 + 2;
  work.resize(static_cast<std::size_t>(keep * len));
  std::vector<float*> b(static_cast<std::size_t>(keep));
  for (int q = 0; q < keep; ++q) {
    b[q] = work.data() + q * len;
    std::copy(p[q], p[q] + len, b[q]);
  }
  auto exchange = [len](float* __restrict lo, float* __restrict hi) {
    for (std::int64_t i = 0; i < len; ++i) {
      const float a = lo[i], c = hi[i];
      lo[i] = std::min(a, c);
      hi[i] = std::max(a, c);
    }
  };
  int size = keep;
  for (int next = keep; next < n; ++next) {
    for (int t = 1; t < size; ++t) exchange(b[0], b[t]);                  // b[0] = minimum
    for (int t = 1; t < size - 1; ++t) exchange(b[t], b[size - 1]);       // b[size - 1] = maximum
    std::copy(p[next], p[next] + len, b[0]);  // drop both, take the next value in the minimum's place
    --size;
  }
  const float *x = b[0], *y = b[1], *z = b[2];
  for (std::int64_t i = 0; i < len; ++i) {
    const float lo = std::min(x[i], y[i]), hi = std::max(x[i], y[i]);
    out[i] = std::max(lo, std::min(hi, z[i]));
  }
}

}  // namespace

Image median3(const Image& in) {
  const auto& d = in.grid.dims;
  Image out(in.grid);
  const std::int64_t rz = d[2] > 1 ? 1 : 0, ry = d[1] > 1 ? 1 : 0, rx = d[0] > 1 ? 1 : 0;
  const int full = static_cast<int>((2 * rx + 1) * (2 * ry + 1) * (2 * rz + 1));
  parallel_for(0, d[1] * d[2], 8, [&](std::int64_t lo, std::int64_t hi) {
    float buf[27];
    std::vector<float> work;
    const float* rows[27];
    for (std::int64_t r = lo; r < hi; ++r) {
      const std::int64_t j = r % d[1], k = r / d[1];
      const std::int64_t k0 = std::max<std::int64_t>(k - rz, 0), k1 = std::min(k + rz, d[2] - 1);
      const std::int64_t j0 = std::max<std::int64_t>(j - ry, 0), j1 = std::min(j + ry, d[1] - 1);
      auto generic = [&](std::int64_t i) {
        const std::int64_t i0 = std::max<std::int64_t>(i - rx, 0), i1 = std::min(i + rx, d[0] - 1);
        int n = 0;
        for (std::int64_t kk = k0; kk <= k1; ++kk)
          for (std::int64_t jj = j0; jj <= j1; ++jj) {
            const float* row = in.data.data() + in.grid.index(0, jj, kk);
            for (std::int64_t ii = i0; ii <= i1; ++ii) buf[n++] = row[ii];
          }
        std::nth_element(buf, buf + n / 2, buf + n);
        out.data[in.grid.index(i, j, k)] = buf[n / 2];
      };
      const bool interior_row = (k1 - k0 == 2 * rz) && (j1 - j0 == 2 * ry);
      if (!interior_row || d[0] < 3) {
        for (std::int64_t i = 0; i < d[0]; ++i) generic(i);
        continue;
      }
      int q = 0;
      for (std::int64_t kk = k0; kk <= k1; ++kk)
        for (std::int64_t jj = j0; jj <= j1; ++jj)
          for (std::int64_t dx = -1; dx <= 1; ++dx) rows[q++] = in.data.data() + in.grid.index(1 + dx, jj, kk);
      forgetful_median(rows, full, d[0] - 2, out.data.data() + in.grid.index(1, j, k), work);
      generic(0);
      generic(d[0] - 1);
    }
  });
  return out;
}

MedianOut median_run(const MedianIn& in, const MedianParams& p, const Context& ctx) {
  if (p.apply < 0.5) {
    ctx.log("median skipped: apply = 0");
    return {in.image};
  }
  if (p.threshold > 0 && !(p.noise_sigma > p.threshold)) {
    char line[96];
    std::snprintf(line, sizeof line, "median skipped: noise sigma %.4g <= threshold %.4g", p.noise_sigma, p.threshold);
    ctx.log(line);
    return {in.image};
  }
  return {std::make_shared<Image>(median3(*in.image))};
}

NodeType median_node() {
  return NodeSpec<MedianIn, MedianOut, MedianParams>("filter.median", 2)
      .doc("Median of the 3x3 (2D) or 3x3x3 (3D) in-image neighbourhood. With threshold > 0 it filters only when "
           "noise_sigma > threshold, and apply: 0 passes the image through (bind it to denoise.optimise_parameters' "
           "median decision; the thesis's rule is in docs/denoising.md).")
      .input("image", &MedianIn::image, "image to filter")
      .output("filtered", &MedianOut::filtered, "median-filtered (or unchanged) image")
      .param("threshold", &MedianParams::threshold, "intensity", any_value(), "noise level above which to filter; <= 0 = always")
      .param("noise_sigma", &MedianParams::noise_sigma, "intensity", at_least(0.0), "the image's noise sd")
      .param("apply", &MedianParams::apply, "", in_range(0.0, 1.0), "1 = filter (subject to threshold), 0 = pass through")
      .run(&median_run);
}

}  // namespace mf::nodes::filter
