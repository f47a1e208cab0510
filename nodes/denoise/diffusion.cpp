#include "nodes/denoise/diffusion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "nodes/denoise/aos.h"
#include "nodes/denoise/fast_math.h"
#include "nodes/denoise/format.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::ordered_sum;

namespace {

// Diffusivities of u = s^2 / lambda^2.
template <int M>
struct Weickert {
  float c, floor;
  float operator()(float u) const {
    float um = u;
    for (int i = 1; i < M; ++i) um *= u;
    return 1.0f - exp_neg(-c / std::max(um, 1e-30f), floor);
  }
};
struct PeronaMalikExp {
  float floor;
  float operator()(float u) const { return exp_neg(-u, floor); }
};
struct PeronaMalikRational {
  float operator()(float u) const { return 1.0f / (1.0f + u); }
};

struct Layout {
  std::int64_t nx, ny, nz;
  std::int64_t row(std::int64_t j, std::int64_t k) const {
    return nx * (std::clamp<std::int64_t>(j, 0, ny - 1) + ny * std::clamp<std::int64_t>(k, 0, nz - 1));
  }
};

// g of one row's interior [lo, hi) from central differences of S; restrict lets the loop vectorise.
template <class G>
void conductance_row(const float* __restrict s0, const float* __restrict sym, const float* __restrict syp,
                     const float* __restrict szm, const float* __restrict szp, float* __restrict gr,
                     std::int64_t lo, std::int64_t hi, float cx, float cy, float cz, float inv_lambda2, G gf) {
  for (std::int64_t i = lo; i < hi; ++i) {
    const float gx = (s0[i + 1] - s0[i - 1]) * cx, gy = (syp[i] - sym[i]) * cy, gz = (szp[i] - szm[i]) * cz;
    gr[i] = gf((gx * gx + gy * gy + gz * gz) * inv_lambda2);
  }
}

// g at every voxel from central differences of the (regularised) image S; borders replicate.
template <class G>
void conductance(const float* S, float* g, const Layout& L, const float c[3], float inv_lambda2, G gf) {
  const float cx = c[0], cy = c[1], cz = c[2];
  parallel_for(0, L.ny * L.nz, 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t r = lo; r < hi; ++r) {
      const std::int64_t j = r % L.ny, k = r / L.ny;
      const float* s0 = S + L.row(j, k);
      const float *sym = S + L.row(j - 1, k), *syp = S + L.row(j + 1, k);
      const float *szm = S + L.row(j, k - 1), *szp = S + L.row(j, k + 1);
      float* gr = g + L.row(j, k);
      auto edge = [&](std::int64_t i, std::int64_t im, std::int64_t ip) {
        const float gx = (s0[ip] - s0[im]) * cx, gy = (syp[i] - sym[i]) * cy, gz = (szp[i] - szm[i]) * cz;
        gr[i] = gf((gx * gx + gy * gy + gz * gz) * inv_lambda2);
      };
      const std::int64_t nx = L.nx;
      edge(0, 0, std::min<std::int64_t>(1, nx - 1));
      conductance_row(s0, sym, syp, szm, szp, gr, 1, nx - 1, cx, cy, cz, inv_lambda2, gf);
      if (nx > 1) edge(nx - 1, nx - 2, nx - 1);
    }
  });
}

// One row of the explicit update; restrict lets the compiler vectorise over x (the inputs may alias each
// other at the border, which is harmless since they are only read).
void update_row(const float* __restrict i0, const float* __restrict iym, const float* __restrict iyp,
                const float* __restrict izm, const float* __restrict izp, const float* __restrict g0,
                const float* __restrict gym, const float* __restrict gyp, const float* __restrict gzm,
                const float* __restrict gzp, float* __restrict out, std::int64_t lo, std::int64_t hi, float wx,
                float wy, float wz, float h) {
  for (std::int64_t i = lo; i < hi; ++i) {
    const float c = i0[i], gc = g0[i];
    const float fx = (gc + g0[i + 1]) * (i0[i + 1] - c) - (gc + g0[i - 1]) * (c - i0[i - 1]);
    const float fy = (gc + gyp[i]) * (iyp[i] - c) - (gc + gym[i]) * (c - iym[i]);
    const float fz = (gc + gzp[i]) * (izp[i] - c) - (gc + gzm[i]) * (c - izm[i]);
    out[i] = c + h * (wx * fx + wy * fy + wz * fz);
  }
}

// One explicit step I -> O; returns sum |O - I|. Face conductance = mean of the two voxels' g; a clamped
// neighbour is the voxel itself, so border faces carry no flux.
double step(const float* I, const float* g, float* O, const Layout& L, const float w[3], float half_dt) {
  const std::int64_t rows = L.ny * L.nz;
  const std::int64_t block = std::max<std::int64_t>(1, 8192 / L.nx);
  const float wx = w[0], wy = w[1], wz = w[2];
  return ordered_sum(rows, block, [&](std::int64_t lo, std::int64_t hi) {
    double change = 0;
    for (std::int64_t r = lo; r < hi; ++r) {
      const std::int64_t j = r % L.ny, k = r / L.ny;
      const std::int64_t o = L.row(j, k), oym = L.row(j - 1, k), oyp = L.row(j + 1, k), ozm = L.row(j, k - 1),
                         ozp = L.row(j, k + 1);
      const float *i0 = I + o, *iym = I + oym, *iyp = I + oyp, *izm = I + ozm, *izp = I + ozp;
      const float *g0 = g + o, *gym = g + oym, *gyp = g + oyp, *gzm = g + ozm, *gzp = g + ozp;
      float* out = O + o;
      const std::int64_t nx = L.nx;
      auto edge = [&](std::int64_t i, std::int64_t im, std::int64_t ip) {
        const float c = i0[i], gc = g0[i];
        const float fx = (gc + g0[ip]) * (i0[ip] - c) - (gc + g0[im]) * (c - i0[im]);
        const float fy = (gc + gyp[i]) * (iyp[i] - c) - (gc + gym[i]) * (c - iym[i]);
        const float fz = (gc + gzp[i]) * (izp[i] - c) - (gc + gzm[i]) * (c - izm[i]);
        out[i] = c + half_dt * (wx * fx + wy * fy + wz * fz);
      };
      edge(0, 0, std::min<std::int64_t>(1, nx - 1));
      update_row(i0, iym, iyp, izm, izp, g0, gym, gyp, gzm, gzp, out, 1, nx - 1, wx, wy, wz, half_dt);
      if (nx > 1) edge(nx - 1, nx - 2, nx - 1);
      // Eight partial sums so that the loop vectorises without reassociating one float sum.
      float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
      std::int64_t i = 0;
      for (; i + 8 <= nx; i += 8)
        for (int l = 0; l < 8; ++l) acc[l] += std::abs(out[i + l] - i0[i + l]);
      for (; i < nx; ++i) acc[0] += std::abs(out[i] - i0[i]);
      for (float a : acc) change += a;
    }
    return change;
  });
}

// One AOS step cur -> next; returns sum |next - cur| like step().
double aos_step_change(const Image& cur, const float* g, Image& next, double h) {
  aos_step(cur.data.data(), g, next.data.data(), cur.grid, h);
  return ordered_sum(static_cast<std::int64_t>(cur.data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    double a = 0;
    for (std::int64_t v = lo; v < hi; ++v) a += std::abs(next.data[v] - cur.data[v]);
    return a;
  });
}

template <class G>
Image run_scheme(const Image& in, const DiffusionSchedule& s, const Context& ctx, DiffusionStats* stats, G gf) {
  const Grid& grid = in.grid;
  const Layout L{grid.dims[0], grid.dims[1], grid.dims[2]};
  float c[3], w[3];
  for (int a = 0; a < 3; ++a) {
    const bool active = grid.dims[a] > 1;
    c[a] = active ? static_cast<float>(0.5 / grid.spacing[a]) : 0.0f;
    w[a] = active ? static_cast<float>(1.0 / (grid.spacing[a] * grid.spacing[a])) : 0.0f;
  }
  const bool aos = s.scheme == "aos";
  const double limit = stable_time_step(grid);
  if (!aos && s.dt_mm2 > limit * (1 + 1e-9))
    throw Error("time step dt_mm2 = " + fmt(s.dt_mm2) + " exceeds the stable limit " + fmt(limit) +
                    " mm^2 of the explicit scheme on this grid",
                "use dt_mm2: 0 (the stable limit), a smaller step, or scheme: aos, which is stable for any step");
  const double dt = s.dt_mm2 > 0 ? s.dt_mm2 : aos ? kAosDefaultStep : limit;
  const auto n = static_cast<std::int64_t>(in.data.size());
  const double mean0 =
      ordered_sum(n, 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
        double a = 0;
        for (std::int64_t v = lo; v < hi; ++v) a += std::abs(in.data[v]);
        return a;
      }) / static_cast<double>(std::max<std::int64_t>(n, 1));

  Image cur = in, next(grid);
  std::vector<float> g(in.data.size()), smoothed, scratch;
  DiffusionStats st;
  while (st.iterations < s.max_iterations && st.time < s.max_time_mm2 * (1 - 1e-12)) {
    const double t = st.time;
    const double lambda = s.alpha_mm2 > 0 ? s.lambda0 * std::exp(-t / s.alpha_mm2) : s.lambda0;
    const double sigma = s.beta_mm2 > 0 ? std::max(0.0, s.sigma0_mm * (1 - t / s.beta_mm2)) : s.sigma0_mm;
    const float inv_l2 = static_cast<float>(std::min(1.0 / std::max(lambda * lambda, 1e-300), 1e30));
    if (sigma > 0) {
      smoothed.resize(in.data.size());
      scratch.resize(in.data.size());
      gaussian_blur(cur.data.data(), smoothed.data(), scratch.data(), grid, {sigma, sigma, sigma});  // Catte et al. 1992, eq. 3.5
      conductance(smoothed.data(), g.data(), L, c, inv_l2, gf);
    } else {
      conductance(cur.data.data(), g.data(), L, c, inv_l2, gf);
    }
    const double h = std::min(dt, s.max_time_mm2 - t);
    const double change = aos ? aos_step_change(cur, g.data(), next, h)
                              : step(cur.data.data(), g.data(), next.data.data(), L, w, static_cast<float>(0.5 * h));
    cur.data.swap(next.data);
    st.time += h;
    ++st.iterations;
    ctx.progress(std::min(1.0, st.time / s.max_time_mm2));
    ctx.check_cancelled();
    if (s.tolerance > 0 && change / (static_cast<double>(n) * h) < s.tolerance * mean0) {
      st.converged = true;
      break;
    }
  }
  if (stats) *stats = st;
  return cur;
}

template <int M>
Image run_weickert(const Image& in, const DiffusionSchedule& s, const Context& ctx, DiffusionStats* stats) {
  return run_scheme(in, s, ctx, stats, Weickert<M>{static_cast<float>(weickert_constant(M)), opaque(kExpFloor)});
}

}  // namespace

double stable_time_step(const Grid& grid) {
  double sum = 0;
  for (int a = 0; a < 3; ++a)
    if (grid.dims[a] > 1) sum += 1.0 / (grid.spacing[a] * grid.spacing[a]);
  return sum > 0 ? 0.5 / sum : 1.0;
}

double weickert_constant(int m) {
  // Newton on f(C) = exp(C) - 1 - 2mC from the right of its positive root.
  double c = 1.0 + std::log(2.0 * m) * 2.0;
  for (int i = 0; i < 100; ++i) {
    const double f = std::exp(c) - 1 - 2.0 * m * c, df = std::exp(c) - 2.0 * m;
    const double next = c - f / df;
    if (std::abs(next - c) < 1e-14) return next;
    c = next;
  }
  return c;
}

double diffusivity(Diffusivity kind, double s, double lambda, int m) {
  const double u = (s / lambda) * (s / lambda);
  switch (kind) {
    case Diffusivity::weickert: return u <= 0 ? 1.0 : 1.0 - std::exp(-weickert_constant(m) / std::pow(u, m));
    case Diffusivity::perona_malik_exp: return std::exp(-u);
    case Diffusivity::perona_malik_rational: return 1.0 / (1.0 + u);
  }
  return 1.0;
}

Image diffuse(const Image& in, const DiffusionSchedule& s, const Context& ctx, DiffusionStats* stats) {
  if (!(s.lambda0 > 0))
    throw Error("lambda0 = " + fmt(s.lambda0) + " is not positive", "lambda0 is a gradient threshold in intensity/mm");
  if (s.scheme != "aos" && s.scheme != "explicit")
    throw Error("unknown diffusion scheme '" + s.scheme + "'", "use scheme: aos or scheme: explicit");
  switch (s.diffusivity) {
    case Diffusivity::perona_malik_exp: return run_scheme(in, s, ctx, stats, PeronaMalikExp{opaque(kExpFloor)});
    case Diffusivity::perona_malik_rational: return run_scheme(in, s, ctx, stats, PeronaMalikRational{});
    case Diffusivity::weickert: break;
  }
  switch (s.m) {
    case 1: return run_weickert<1>(in, s, ctx, stats);
    case 2: return run_weickert<2>(in, s, ctx, stats);
    case 3: return run_weickert<3>(in, s, ctx, stats);
    case 4: return run_weickert<4>(in, s, ctx, stats);
    case 5: return run_weickert<5>(in, s, ctx, stats);
    case 6: return run_weickert<6>(in, s, ctx, stats);
    default: break;
  }
  throw Error("Weickert exponent m = " + std::to_string(s.m) + " is outside 1..6",
              "m = 4 is Weickert's recommendation, m = 1 the measured best on MR (bench/RESULTS.md)");
}

}  // namespace mf::nodes::denoise
