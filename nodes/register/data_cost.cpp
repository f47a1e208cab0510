#include "nodes/register/data_cost.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "framework/context.h"
#include "nodes/image/interpolate.h"

namespace mf::nodes::registration {

namespace {

// The working-grid voxels within `support` spacings of control point p, and their B-spline weights (lattice
// axes need not align with the image's, so the window's corners are mapped and their bounding box taken,
// then filtered exactly).
struct Window {
  std::vector<std::int64_t> voxels;
  std::vector<float> weights;
  std::int64_t box_lo[3], box_hi[3];  ///< the voxels' index bounding box
  std::vector<double> axis_weight;    ///< scratch: the 1D factors along each axis of the box
};

// The centred cubic B-spline basis (2/3 at 0, 1/6 at +-1, 0 beyond +-2).
double bspline_basis(double x) {
  x = std::abs(x);
  if (x >= 2) return 0;
  if (x >= 1) return (2 - x) * (2 - x) * (2 - x) / 6;
  return 2.0 / 3 - x * x + x * x * x / 2;
}

// A window's 1D factor at lattice offset `off` from its control point: the basis within `support`, else 0.
double window_factor(double off, double support) { return off < -support || off >= support ? 0.0 : bspline_basis(off); }

// Where the lattice has the working grid's orientation: lattice index t_a = t0[a] + i_a step[a].
struct AxisMaps {
  std::array<double, 3> t0, step;
};

std::optional<AxisMaps> axis_maps(const Grid& g, const Grid& lattice, const IndexMap& to_lattice) {
  if (!lattice.same_orientation(g)) return std::nullopt;
  AxisMaps m;
  m.t0 = to_lattice(g.to_world({0, 0, 0}));
  for (int a = 0; a < 3; ++a) m.step[a] = g.spacing[a] / lattice.spacing[a];
  return m;
}

void collect_window(const Grid& g, const Grid& lattice, const IndexMap& to_lattice, const std::optional<AxisMaps>& axes,
                    std::int64_t p, const Image* mask, double support, Window& win) {
  const std::int64_t li = p % lattice.dims[0], lj = (p / lattice.dims[0]) % lattice.dims[1], lk = p / (lattice.dims[0] * lattice.dims[1]);
  const std::array<double, 3> c{double(li), double(lj), double(lk)};
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int corner = 0; corner < 8; ++corner) {
    std::array<double, 3> t = c;
    for (int a = 0; a < 3; ++a)
      if (lattice.dims[a] > 1) t[a] += ((corner >> a) & 1) ? support : -support;
    const auto ijk = g.to_index(lattice.to_world(t));
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], ijk[a]), hi[a] = std::max(hi[a], ijk[a]);
  }
  win.voxels.clear();
  win.weights.clear();
  std::int64_t* b0 = win.box_lo;
  std::int64_t* b1 = win.box_hi;
  for (int a = 0; a < 3; ++a) {
    b0[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo[a] - 1e-9)));
    b1[a] = std::min<std::int64_t>(g.dims[a] - 1, static_cast<std::int64_t>(std::floor(hi[a] + 1e-9)));
  }
  if (axes) {
    // The lattice has the grid's orientation: a voxel's lattice offset along axis a depends on its index
    // along a only, so the weight is a product of three 1D factors.
    std::vector<double>& w1 = win.axis_weight;
    std::size_t at[3];
    w1.clear();
    for (int a = 0; a < 3; ++a) {
      at[a] = w1.size();
      for (std::int64_t i = b0[a]; i <= b1[a]; ++i) {
        double w = 1;
        if (lattice.dims[a] > 1) {
          const double off = axes->t0[a] + static_cast<double>(i) * axes->step[a] - c[a];
          w = window_factor(off, support);
        }
        w1.push_back(w);
      }
    }
    for (std::int64_t k = b0[2]; k <= b1[2]; ++k) {
      const double wk = w1[at[2] + std::size_t(k - b0[2])];
      if (wk == 0) continue;
      for (std::int64_t j = b0[1]; j <= b1[1]; ++j) {
        const double wjk = w1[at[1] + std::size_t(j - b0[1])] * wk;
        if (wjk == 0) continue;
        const std::int64_t row = g.index(0, j, k);
        for (std::int64_t i = b0[0]; i <= b1[0]; ++i) {
          const double w = w1[at[0] + std::size_t(i - b0[0])] * wjk;
          const std::int64_t v = row + i;
          if (w > 0 && (!mask || mask->data[v] > 0.5f)) win.voxels.push_back(v), win.weights.push_back(static_cast<float>(w));
        }
      }
    }
    return;
  }
  for (std::int64_t k = b0[2]; k <= b1[2]; ++k)
    for (std::int64_t j = b0[1]; j <= b1[1]; ++j)
      for (std::int64_t i = b0[0]; i <= b1[0]; ++i) {
        const auto t = to_lattice(g.to_world({double(i), double(j), double(k)}));
        double w = 1;
        for (int a = 0; a < 3; ++a)
          if (lattice.dims[a] > 1) w *= window_factor(t[a] - c[a], support);
        const std::int64_t v = g.index(i, j, k);
        if (w > 0 && (!mask || mask->data[v] > 0.5f)) win.voxels.push_back(v), win.weights.push_back(static_cast<float>(w));
      }
}

// Weighted costs of fixed samples f against moving samples m (weights w, summing to sum_w).
double weighted_cost(Metric metric, const std::vector<float>& f, const std::vector<float>& m, const std::vector<float>& w,
                     double sum_w) {
  const std::size_t n = f.size();
  if (metric == Metric::Sad || metric == Metric::Ssd) {
    double s = 0;
    if (metric == Metric::Sad)
      for (std::size_t i = 0; i < n; ++i) s += w[i] * std::abs(f[i] - m[i]);
    else
      for (std::size_t i = 0; i < n; ++i) s += w[i] * (f[i] - m[i]) * (f[i] - m[i]);
    return s / sum_w;
  }
  // ncc
  double mf = 0, mm = 0;
  for (std::size_t i = 0; i < n; ++i) mf += w[i] * f[i], mm += w[i] * m[i];
  mf /= sum_w, mm /= sum_w;
  double sff = 0, smm = 0, sfm = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = f[i] - mf, b = m[i] - mm;
    sff += w[i] * a * a, smm += w[i] * b * b, sfm += w[i] * a * b;
  }
  return sff > 0 && smm > 0 ? -sfm / std::sqrt(sff * smm) : 0.0;
}

double window_nmi(const std::vector<float>& f, const std::vector<float>& m, const std::vector<float>& w, float flo, float fhi,
                  float mlo, float mhi) {
  constexpr int kBins = 16;
  double joint[kBins][kBins] = {}, pf[kBins] = {}, pm[kBins] = {};
  const double fs = kBins / std::max(1e-6f, fhi - flo), ms = kBins / std::max(1e-6f, mhi - mlo);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const int a = std::clamp(static_cast<int>((f[i] - flo) * fs), 0, kBins - 1);
    const int b = std::clamp(static_cast<int>((m[i] - mlo) * ms), 0, kBins - 1);
    joint[a][b] += w[i];
  }
  double n = 0;
  for (float x : w) n += x;
  double hf = 0, hm = 0, hj = 0;
  for (int a = 0; a < kBins; ++a)
    for (int b = 0; b < kBins; ++b) {
      const double p = joint[a][b] / n;
      pf[a] += p, pm[b] += p;
      if (p > 0) hj -= p * std::log(p);
    }
  for (int a = 0; a < kBins; ++a) {
    if (pf[a] > 0) hf -= pf[a] * std::log(pf[a]);
    if (pm[a] > 0) hm -= pm[a] * std::log(pm[a]);
  }
  return hj > 0 ? -(hf + hm) / hj : -2.0;
}

// A label's shift in working-grid index units, split for trilinear sampling: every window voxel is an
// integer index, so all share one set of weights and offsets (the fast path samples without clamping).
// Only the taps that carry weight are kept: an axis label on a grid of the lattice's orientation moves
// along one index axis, so 2 taps instead of 8 (1 for the zero label).
struct Shift {
  std::array<double, 3> index;
  std::int64_t floor[3];
  bool has_upper[3];  ///< the +1 tap along the axis carries weight
  int taps = 0;
  float weight[8];
  std::int64_t offset[8];
};

Shift make_shift(const std::array<double, 3>& index, const std::array<std::int64_t, 3>& dims) {
  Shift s;
  s.index = index;
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(index[a]);
    s.floor[a] = static_cast<std::int64_t>(f);
    frac[a] = index[a] - f;
    s.has_upper[a] = frac[a] > 0;
  }
  const std::int64_t sx = 1, sy = dims[0], sz = dims[0] * dims[1];
  for (int c = 0; c < 8; ++c) {
    double w = 1;
    std::int64_t off = s.floor[0] * sx + s.floor[1] * sy + s.floor[2] * sz;
    for (int a = 0; a < 3; ++a) {
      const bool up = (c >> a) & 1;
      w *= up ? frac[a] : 1 - frac[a];
      if (up && s.has_upper[a]) off += a == 0 ? sx : a == 1 ? sy : sz;
    }
    if (static_cast<float>(w) == 0.0f) continue;
    s.weight[s.taps] = static_cast<float>(w);
    s.offset[s.taps] = off;
    ++s.taps;
  }
  return s;
}

// The warped image with `margin` voxels of its border values replicated beyond each face: a shifted
// window that leaves the grid reads there what the clamped sampling reads, on the fast path (a third of a
// head's control points have windows at the border).
struct Padded {
  std::array<std::int64_t, 3> dims, margin;
  std::vector<float> data;
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return (i + margin[0]) + dims[0] * ((j + margin[1]) + dims[1] * (k + margin[2]));
  }
};

Padded padded(const Image& img, const std::array<std::int64_t, 3>& margin) {
  Padded p;
  const auto& d = img.grid.dims;
  p.margin = margin;
  for (int a = 0; a < 3; ++a) p.dims[a] = d[a] + 2 * margin[a];
  p.data.resize(static_cast<std::size_t>(p.dims[0] * p.dims[1] * p.dims[2]));
  parallel_for(0, p.dims[1] * p.dims[2], 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const std::int64_t j = std::clamp<std::int64_t>(row % p.dims[1] - margin[1], 0, d[1] - 1);
      const std::int64_t k = std::clamp<std::int64_t>(row / p.dims[1] - margin[2], 0, d[2] - 1);
      const float* src = &img.data[static_cast<std::size_t>(d[0] * (j + d[1] * k))];
      float* dst = &p.data[static_cast<std::size_t>(p.dims[0] * row)];
      for (std::int64_t i = 0; i < p.dims[0]; ++i) dst[i] = src[std::clamp<std::int64_t>(i - margin[0], 0, d[0] - 1)];
    }
  });
  return p;
}

// Whether every voxel of the window, shifted, has its taps inside the padded image.
bool shift_inside(const Window& win, const Shift& s, const Padded& pad) {
  for (int a = 0; a < 3; ++a)
    if (win.box_lo[a] + pad.margin[a] + s.floor[a] < 0 ||
        win.box_hi[a] + pad.margin[a] + s.floor[a] + (s.has_upper[a] ? 1 : 0) > pad.dims[a] - 1)
      return false;
  return true;
}

// The weighted SAD (or SSD) of one window under a two-tap shift, summed in float in one pass with four
// running sums (no moving samples stored, no serial chain): the common label of the common metrics, and
// most of a level's time. Each window has at most a few thousand voxels, so float sums lose nothing.
float two_tap_cost(bool sad, const float* f, const float* w, const std::int64_t* vox, std::size_t n, const float* data,
                   const Shift& sh) {
  const float w0 = sh.weight[0], w1 = sh.weight[1];
  const float* p0 = data + sh.offset[0];
  const float* p1 = data + sh.offset[1];
  float s[4] = {0, 0, 0, 0};
  std::size_t i = 0;
  auto term = [&](std::size_t k) {
    const float r = f[k] - (w0 * p0[vox[k]] + w1 * p1[vox[k]]);
    return w[k] * (sad ? std::abs(r) : r * r);
  };
  for (; i + 4 <= n; i += 4)
    for (int c = 0; c < 4; ++c) s[c] += term(i + c);
  for (; i < n; ++i) s[0] += term(i);
  return (s[0] + s[1]) + (s[2] + s[3]);
}

// The separable path, where the lattice has the grid's orientation and the cost is a sum over voxels (SAD,
// SSD, pointwise MI): a window's weight is a product of 1D B-spline factors and a label shifts every voxel
// of it alike, so each label's per-voxel cost image is reduced along x, then y, then z. Each voxel is read
// once per label, where gathering every window read it once per window holding it (8 times at support 1),
// out of order.

// Along one axis, the voxels each control index's window covers (first, first + 1, ...) and their factors.
struct AxisTaps {
  std::vector<std::int64_t> first;
  std::vector<std::vector<float>> weight;  ///< the B-spline factor (0 beyond the support)
  std::vector<std::vector<float>> count;   ///< 1 where the factor is positive: the window's voxel count
};

// The same windows as collect_window's separable branch, axis by axis.
AxisTaps axis_taps(std::int64_t voxels, std::int64_t controls, double t0, double step, double support) {
  AxisTaps taps;
  for (std::int64_t c = 0; c < controls; ++c) {
    std::int64_t lo = 0, hi = voxels - 1;
    if (controls > 1) {
      lo = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((double(c) - support - t0) / step - 1e-9)));
      hi = std::min<std::int64_t>(voxels - 1, static_cast<std::int64_t>(std::floor((double(c) + support - t0) / step + 1e-9)));
    }
    std::vector<float> w, n;
    for (std::int64_t i = lo; i <= hi; ++i) {
      double f = 1;
      if (controls > 1) {
        f = window_factor(t0 + static_cast<double>(i) * step - double(c), support);
      }
      w.push_back(static_cast<float>(f));
      n.push_back(f > 0 ? 1.0f : 0.0f);
    }
    taps.first.push_back(lo);
    taps.weight.push_back(std::move(w));
    taps.count.push_back(std::move(n));
  }
  return taps;
}

// sums[p * values + v] = sum over control point p's window of its weight times value v at each voxel, the
// weight the product of the three axes' factors (`counting`: their indicators). row(v, j, k, r) writes
// value v along grid row (j, k) into r[0 .. nx). Values go in groups, so that the per-slice partial sums
// stay within a few tens of megabytes whatever the image.
template <class Row>
void separable_sums(const std::array<AxisTaps, 3>& taps, const std::array<std::int64_t, 3>& dims, int values,
                    bool counting, const Row& row, std::vector<float>& sums) {
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  const auto ncx = static_cast<std::int64_t>(taps[0].first.size()), ncy = static_cast<std::int64_t>(taps[1].first.size()),
             ncz = static_cast<std::int64_t>(taps[2].first.size());
  auto factors = [&](int a) -> const std::vector<std::vector<float>>& { return counting ? taps[a].count : taps[a].weight; };
  sums.assign(static_cast<std::size_t>(ncx * ncy * ncz * values), 0.0f);
  const std::int64_t plane = ncx * ncy;
  const int group = static_cast<int>(std::clamp<std::int64_t>((std::int64_t{1} << 23) / std::max<std::int64_t>(1, nz * plane), 1, values));
  std::vector<float> z_partial;  // [k][value in group][cy][cx]
  for (int v0 = 0; v0 < values; v0 += group) {
    const int nv = std::min(group, values - v0);
    z_partial.assign(static_cast<std::size_t>(nz * nv * plane), 0.0f);
    parallel_for(0, nz, 1, [&](std::int64_t lo, std::int64_t hi) {
      std::vector<float> r(static_cast<std::size_t>(nx)), x_partial(static_cast<std::size_t>(nv * ny * ncx));
      for (std::int64_t k = lo; k < hi; ++k) {
        for (std::int64_t j = 0; j < ny; ++j)
          for (int v = 0; v < nv; ++v) {
            row(v0 + v, j, k, r.data());
            float* out = &x_partial[static_cast<std::size_t>((v * ny + j) * ncx)];
            for (std::int64_t cx = 0; cx < ncx; ++cx) {
              const auto& w = factors(0)[static_cast<std::size_t>(cx)];
              const float* rr = r.data() + taps[0].first[static_cast<std::size_t>(cx)];
              float s = 0;
              for (std::size_t i = 0; i < w.size(); ++i) s += w[i] * rr[i];
              out[cx] = s;
            }
          }
        float* zk = &z_partial[static_cast<std::size_t>(k * nv * plane)];
        for (int v = 0; v < nv; ++v)
          for (std::int64_t cy = 0; cy < ncy; ++cy) {
            const auto& w = factors(1)[static_cast<std::size_t>(cy)];
            const std::int64_t j0 = taps[1].first[static_cast<std::size_t>(cy)];
            float* out = zk + (v * ncy + cy) * ncx;
            for (std::size_t t = 0; t < w.size(); ++t) {
              const float* in = &x_partial[static_cast<std::size_t>((v * ny + j0 + std::int64_t(t)) * ncx)];
              for (std::int64_t cx = 0; cx < ncx; ++cx) out[cx] += w[t] * in[cx];
            }
          }
      }
    });
    parallel_for(0, ncz, 1, [&](std::int64_t lo, std::int64_t hi) {
      std::vector<float> acc(static_cast<std::size_t>(nv * plane));
      for (std::int64_t cz = lo; cz < hi; ++cz) {
        std::fill(acc.begin(), acc.end(), 0.0f);
        const auto& w = factors(2)[static_cast<std::size_t>(cz)];
        const std::int64_t k0 = taps[2].first[static_cast<std::size_t>(cz)];
        for (std::size_t t = 0; t < w.size(); ++t) {
          const float* in = &z_partial[static_cast<std::size_t>((k0 + std::int64_t(t)) * nv * plane)];
          for (std::int64_t q = 0; q < nv * plane; ++q) acc[static_cast<std::size_t>(q)] += w[t] * in[q];
        }
        for (int v = 0; v < nv; ++v)
          for (std::int64_t q = 0; q < plane; ++q)
            sums[static_cast<std::size_t>((cz * plane + q) * values + v0 + v)] = acc[static_cast<std::size_t>(v * plane + q)];
      }
    });
  }
}

// The SAD / SSD / pointwise-MI unary on the separable path (see above); the same definition as the window path.
std::vector<float> separable_cost(const Image& fixed, const Padded& pad, const Image* mask, const Grid& lattice,
                                  const AxisMaps& axes, const std::vector<Shift>& shift, bool sad, const PmiTable* pmi,
                                  double support) {
  const Grid& g = fixed.grid;
  std::array<AxisTaps, 3> taps;
  for (int a = 0; a < 3; ++a) taps[a] = axis_taps(g.dims[a], lattice.dims[a], axes.t0[a], axes.step[a], support);
  const std::int64_t nx = g.dims[0];
  auto mask_row = [&](std::int64_t j, std::int64_t k) { return mask ? &mask->data[static_cast<std::size_t>(g.index(0, j, k))] : nullptr; };
  // The windows' weight sums and voxel counts (in the mask), once.
  std::vector<float> sum_w, count;
  auto in_mask = [&](int, std::int64_t j, std::int64_t k, float* r) {
    const float* m = mask_row(j, k);
    for (std::int64_t i = 0; i < nx; ++i) r[i] = !m || m[i] > 0.5f ? 1.0f : 0.0f;
  };
  separable_sums(taps, g.dims, 1, false, in_mask, sum_w);
  separable_sums(taps, g.dims, 1, true, in_mask, count);
  const int num_labels = static_cast<int>(shift.size());
  auto residual = [&](int l, std::int64_t j, std::int64_t k, float* r) {
    const float* f = &fixed.data[static_cast<std::size_t>(g.index(0, j, k))];
    const float* base = pad.data.data() + pad.index(0, j, k);
    const Shift& sh = shift[static_cast<std::size_t>(l)];
    // r = the shifted moving row, then the per-voxel cost against f.
    if (sh.taps == 1) {
      const float w0 = sh.weight[0];
      const float* p0 = base + sh.offset[0];
      for (std::int64_t i = 0; i < nx; ++i) r[i] = w0 * p0[i];
    } else if (sh.taps == 2) {
      const float w0 = sh.weight[0], w1 = sh.weight[1];
      const float* p0 = base + sh.offset[0];
      const float* p1 = base + sh.offset[1];
      for (std::int64_t i = 0; i < nx; ++i) r[i] = w0 * p0[i] + w1 * p1[i];
    } else {
      for (std::int64_t i = 0; i < nx; ++i) {
        float v = 0;
        for (int c = 0; c < sh.taps; ++c) v += sh.weight[c] * base[i + sh.offset[c]];
        r[i] = v;
      }
    }
    if (pmi)
      for (std::int64_t i = 0; i < nx; ++i) r[i] = (*pmi)(f[i], r[i]);
    else if (sad)
      for (std::int64_t i = 0; i < nx; ++i) r[i] = std::abs(f[i] - r[i]);
    else
      for (std::int64_t i = 0; i < nx; ++i) r[i] = (f[i] - r[i]) * (f[i] - r[i]);
    if (const float* m = mask_row(j, k))
      for (std::int64_t i = 0; i < nx; ++i) r[i] = m[i] > 0.5f ? r[i] : 0.0f;
  };
  std::vector<float> unary;
  separable_sums(taps, g.dims, num_labels, false, residual, unary);
  const std::int64_t points = lattice.voxel_count();
  parallel_for(0, points, 256, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t p = lo; p < hi; ++p) {
      const bool empty = count[static_cast<std::size_t>(p)] < 7.5f;
      const float inv = empty ? 0.0f : 1.0f / sum_w[static_cast<std::size_t>(p)];
      for (int l = 0; l < num_labels; ++l) unary[static_cast<std::size_t>(p * num_labels + l)] *= inv;
    }
  });
  return unary;
}

}  // namespace

std::vector<float> data_cost(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                             const std::vector<std::array<float, 3>>& labels, Metric metric, double support,
                             const PmiTable* pmi) {
  const Grid& g = fixed.grid;
  const std::int64_t num_points = lattice.voxel_count();
  const int num_labels = static_cast<int>(labels.size());
  const IndexMap to_lattice(lattice);
  const auto axes = axis_maps(g, lattice, to_lattice);
  const ImageSampler sampler(warped, Interpolation::Linear);
  const auto [flo, fhi] = std::minmax_element(fixed.data.begin(), fixed.data.end());
  const auto [mlo, mhi] = std::minmax_element(warped.data.begin(), warped.data.end());
  // A label's shift in working-grid index units (the grid is linear, so the same everywhere).
  std::vector<std::array<double, 3>> shift_index;
  const IndexMap to_index(g);
  const std::array<double, 3> zero = to_index(g.origin);
  std::array<std::int64_t, 3> margin{0, 0, 0};
  for (int l = 0; l < num_labels; ++l) {
    const auto t = to_index({g.origin[0] + labels[l][0], g.origin[1] + labels[l][1], g.origin[2] + labels[l][2]});
    shift_index.push_back({t[0] - zero[0], t[1] - zero[1], t[2] - zero[2]});
    for (int a = 0; a < 3; ++a)
      if (g.dims[a] > 1) margin[a] = std::max(margin[a], static_cast<std::int64_t>(std::ceil(std::abs(shift_index.back()[a]))) + 1);
  }
  const Padded pad = padded(warped, margin);
  std::vector<Shift> shift;
  for (const auto& t : shift_index) shift.push_back(make_shift(t, pad.dims));
  // The separable path needs every label's taps inside the padding: always, but for a shift along a flat axis.
  const bool all_inside = std::all_of(shift.begin(), shift.end(), [&](const Shift& sh) {
    for (int a = 0; a < 3; ++a)
      if (sh.floor[a] + margin[a] < 0 || sh.floor[a] + (sh.has_upper[a] ? 1 : 0) > margin[a]) return false;
    return true;
  });
  if (axes && (pmi || metric == Metric::Sad || metric == Metric::Ssd) && all_inside)
    return separable_cost(fixed, pad, mask, lattice, *axes, shift, metric == Metric::Sad, pmi, support);
  std::vector<float> unary(static_cast<std::size_t>(num_points * num_labels), 0.0f);
  const float* w_data = pad.data.data();
  parallel_for(0, num_points, 4, [&](std::int64_t lo, std::int64_t hi) {
    Window win;
    std::vector<float> f, m;
    std::vector<std::array<double, 3>> base;
    std::vector<std::int64_t> at_pad;  // each window voxel's index in the padded image
    for (std::int64_t p = lo; p < hi; ++p) {
      collect_window(g, lattice, to_lattice, axes, p, mask, support, win);
      if (win.voxels.size() < 8) continue;
      f.resize(win.voxels.size());
      m.resize(win.voxels.size());
      base.resize(win.voxels.size());
      at_pad.resize(win.voxels.size());
      double sum_w = 0;
      for (float w : win.weights) sum_w += w;
      for (std::size_t i = 0; i < win.voxels.size(); ++i) {
        const std::int64_t v = win.voxels[i];
        f[i] = fixed.data[v];
        const std::int64_t vi = v % g.dims[0], vj = (v / g.dims[0]) % g.dims[1], vk = v / (g.dims[0] * g.dims[1]);
        base[i] = {double(vi), double(vj), double(vk)};
        at_pad[i] = pad.index(vi, vj, vk);
      }
      const float inv_sum_w = static_cast<float>(1.0 / sum_w);
      for (int l = 0; l < num_labels; ++l) {
        const Shift& sh = shift[l];
        if (sh.taps == 2 && !pmi && (metric == Metric::Sad || metric == Metric::Ssd) && shift_inside(win, sh, pad)) {
          unary[static_cast<std::size_t>(p * num_labels + l)] =
              two_tap_cost(metric == Metric::Sad, f.data(), win.weights.data(), at_pad.data(), base.size(), w_data, sh) * inv_sum_w;
          continue;
        }
        if (shift_inside(win, sh, pad)) {
          const std::size_t n = base.size();
          const std::int64_t* vox = at_pad.data();
          if (sh.taps == 2) {  // the common case, unrolled
            const float w0 = sh.weight[0], w1 = sh.weight[1];
            const float* p0 = w_data + sh.offset[0];
            const float* p1 = w_data + sh.offset[1];
            for (std::size_t i = 0; i < n; ++i) m[i] = 0.0f + w0 * p0[vox[i]] + w1 * p1[vox[i]];
          } else {
            for (std::size_t i = 0; i < n; ++i) {
              const float* at = w_data + vox[i];
              float v = 0;
              for (int c = 0; c < sh.taps; ++c) v += sh.weight[c] * at[sh.offset[c]];
              m[i] = v;
            }
          }
        } else {
          // Beyond the grid the warped image continues as its border value (no artificial edge at the FOV);
          // the padding covers every label's shift, so this is for flat axes only.
          for (std::size_t i = 0; i < base.size(); ++i) {
            std::array<double, 3> q{base[i][0] + sh.index[0], base[i][1] + sh.index[1], base[i][2] + sh.index[2]};
            for (int a = 0; a < 3; ++a) q[a] = std::clamp(q[a], 0.0, static_cast<double>(g.dims[a] - 1));
            m[i] = sampler.at_index(q, 0.0f);
          }
        }
        double c;
        if (pmi) {
          double s = 0;
          for (std::size_t i = 0; i < f.size(); ++i) s += win.weights[i] * (*pmi)(f[i], m[i]);
          c = s / sum_w;
        } else {
          c = metric == Metric::Nmi ? window_nmi(f, m, win.weights, *flo, *fhi, *mlo, *mhi) : weighted_cost(metric, f, m, win.weights, sum_w);
        }
        unary[static_cast<std::size_t>(p * num_labels + l)] = static_cast<float>(c);
      }
    }
  });
  return unary;
}

}  // namespace mf::nodes::registration
