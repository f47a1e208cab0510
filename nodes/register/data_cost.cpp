#include "nodes/register/data_cost.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "nodes/image/interpolate.h"

namespace mf::nodes::registration {

namespace {

// The working-grid voxels of control point p's cell, as index boxes (lattice axes need not align with the
// image's, so the cell's corners are mapped and their bounding box taken, then filtered exactly).
struct Cell {
  std::vector<std::int64_t> voxels;
};

void collect_cell(const Grid& g, const Grid& lattice, const IndexMap& to_lattice, std::int64_t p, const Image* mask, Cell& cell) {
  const std::int64_t li = p % lattice.dims[0], lj = (p / lattice.dims[0]) % lattice.dims[1], lk = p / (lattice.dims[0] * lattice.dims[1]);
  const std::array<double, 3> c{double(li), double(lj), double(lk)};
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int corner = 0; corner < 8; ++corner) {
    std::array<double, 3> t = c;
    for (int a = 0; a < 3; ++a)
      if (lattice.dims[a] > 1) t[a] += ((corner >> a) & 1) ? 0.5 : -0.5;
    const auto ijk = g.to_index(lattice.to_world(t));
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], ijk[a]), hi[a] = std::max(hi[a], ijk[a]);
  }
  cell.voxels.clear();
  std::int64_t b0[3], b1[3];
  for (int a = 0; a < 3; ++a) {
    b0[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo[a] - 1e-9)));
    b1[a] = std::min<std::int64_t>(g.dims[a] - 1, static_cast<std::int64_t>(std::floor(hi[a] + 1e-9)));
  }
  for (std::int64_t k = b0[2]; k <= b1[2]; ++k)
    for (std::int64_t j = b0[1]; j <= b1[1]; ++j)
      for (std::int64_t i = b0[0]; i <= b1[0]; ++i) {
        const auto t = to_lattice(g.to_world({double(i), double(j), double(k)}));
        bool inside = true;
        for (int a = 0; a < 3; ++a)
          if (lattice.dims[a] > 1) inside = inside && t[a] >= c[a] - 0.5 && t[a] < c[a] + 0.5;
        const std::int64_t v = g.index(i, j, k);
        if (inside && (!mask || mask->data[v] > 0.5f)) cell.voxels.push_back(v);
      }
}

double cell_nmi(const std::vector<float>& f, const std::vector<float>& m, float flo, float fhi, float mlo, float mhi) {
  constexpr int kBins = 16;
  double joint[kBins][kBins] = {}, pf[kBins] = {}, pm[kBins] = {};
  const double fs = kBins / std::max(1e-6f, fhi - flo), ms = kBins / std::max(1e-6f, mhi - mlo);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const int a = std::clamp(static_cast<int>((f[i] - flo) * fs), 0, kBins - 1);
    const int b = std::clamp(static_cast<int>((m[i] - mlo) * ms), 0, kBins - 1);
    joint[a][b] += 1;
  }
  const double n = static_cast<double>(f.size());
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

}  // namespace

std::vector<float> data_cost(const Image& fixed, const Image& warped, const Image* mask, const Grid& lattice,
                             const std::vector<std::array<float, 3>>& labels, Metric metric) {
  const Grid& g = fixed.grid;
  const std::int64_t num_points = lattice.voxel_count();
  const int num_labels = static_cast<int>(labels.size());
  std::vector<float> unary(static_cast<std::size_t>(num_points * num_labels), 0.0f);
  const IndexMap to_lattice(lattice);
  const ImageSampler sampler(warped, Interpolation::Linear);
  const auto [flo, fhi] = std::minmax_element(fixed.data.begin(), fixed.data.end());
  const auto [mlo, mhi] = std::minmax_element(warped.data.begin(), warped.data.end());
  // A label's shift in working-grid index units (the grid is linear, so the same everywhere).
  std::vector<std::array<double, 3>> shift(labels.size());
  const IndexMap to_index(g);
  const std::array<double, 3> zero = to_index(g.origin);
  for (int l = 0; l < num_labels; ++l) {
    const auto t = to_index({g.origin[0] + labels[l][0], g.origin[1] + labels[l][1], g.origin[2] + labels[l][2]});
    for (int a = 0; a < 3; ++a) shift[l][a] = t[a] - zero[a];
  }
  parallel_for(0, num_points, 4, [&](std::int64_t lo, std::int64_t hi) {
    Cell cell;
    std::vector<float> f, m;
    std::vector<std::array<double, 3>> base;
    for (std::int64_t p = lo; p < hi; ++p) {
      collect_cell(g, lattice, to_lattice, p, mask, cell);
      if (cell.voxels.size() < 8) continue;
      f.resize(cell.voxels.size());
      m.resize(cell.voxels.size());
      base.resize(cell.voxels.size());
      for (std::size_t i = 0; i < cell.voxels.size(); ++i) {
        const std::int64_t v = cell.voxels[i];
        f[i] = fixed.data[v];
        base[i] = {double(v % g.dims[0]), double((v / g.dims[0]) % g.dims[1]), double(v / (g.dims[0] * g.dims[1]))};
      }
      for (int l = 0; l < num_labels; ++l) {
        // Beyond the grid the warped image continues as its border value (no artificial edge at the FOV).
        for (std::size_t i = 0; i < base.size(); ++i) {
          std::array<double, 3> q{base[i][0] + shift[l][0], base[i][1] + shift[l][1], base[i][2] + shift[l][2]};
          for (int a = 0; a < 3; ++a) q[a] = std::clamp(q[a], 0.0, static_cast<double>(g.dims[a] - 1));
          m[i] = sampler.at_index(q, 0.0f);
        }
        double c = 0;
        if (metric == Metric::Nmi) c = cell_nmi(f, m, *flo, *fhi, *mlo, *mhi);
        else c = metric_cost(metric, f, m, nullptr);
        unary[static_cast<std::size_t>(p * num_labels + l)] = static_cast<float>(c);
      }
    }
  });
  return unary;
}

}  // namespace mf::nodes::registration
