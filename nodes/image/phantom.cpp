#include "nodes/image/phantom.h"

#include <cmath>
#include <random>

namespace mf::nodes::image {

namespace {

struct Blob {
  double c[3], r, amplitude;
};

// Soft step from 1 inside to 0 outside of a unit-scaled ellipsoid radius, ~1 voxel wide edge.
double inside(double q, double edge) { return 0.5 * (1.0 - std::tanh((q - 1.0) / edge)); }

// The undeformed phantom at a point in normalised coordinates (-1..1 across the volume).
double phantom_at(const double x[3], const std::vector<Blob>& blobs, double edge) {
  auto ell = [&](double a, double b, double c, double ox, double oy, double oz) {
    double dx = (x[0] - ox) / a, dy = (x[1] - oy) / b, dz = (x[2] - oz) / c;
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  double v = 0;
  v += 60 * inside(ell(0.80, 0.90, 0.85, 0, 0, 0), edge);           // soft tissue ("skin" boundary)
  v += 90 * inside(ell(0.70, 0.80, 0.75, 0, 0.02, 0.03), edge);     // bright shell ("bone")
  v -= 70 * inside(ell(0.62, 0.72, 0.67, 0, 0.02, 0.04), edge);     // interior ("brain")
  v += 30 * inside(ell(0.15, 0.25, 0.2, 0.25, 0.1, 0.0), edge);     // two asymmetric organs
  v += 50 * inside(ell(0.12, 0.12, 0.3, -0.3, -0.2, -0.1), edge);
  for (const auto& b : blobs) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += (x[a] - b.c[a]) * (x[a] - b.c[a]);
    v += b.amplitude * std::exp(-d2 / (2 * b.r * b.r));
  }
  return v;
}

}  // namespace

PhantomOut phantom_run(const PhantomIn&, const PhantomParams& p, const Context& ctx) {
  if (p.dims.size() != 3)
    throw Error("dims has " + std::to_string(p.dims.size()) + " values", "give three sizes, e.g. [64, 64, 64]");
  Grid grid;
  for (int a = 0; a < 3; ++a) {
    grid.dims[a] = p.dims[a];
    grid.spacing[a] = p.spacing_mm;
    grid.origin[a] = -0.5 * (p.dims[a] - 1) * p.spacing_mm;  // centred on the world origin
  }
  std::mt19937 rng(static_cast<unsigned>(p.seed));
  std::uniform_real_distribution<double> uni(-1, 1);
  std::vector<Blob> blobs(12);
  for (auto& b : blobs) b = {{0.5 * uni(rng), 0.5 * uni(rng), 0.5 * uni(rng)}, 0.06 + 0.04 * std::abs(uni(rng)), 25 * uni(rng)};
  // Deformation: a sum of 4 smooth vector bumps in normalised space, scaled so the peak is ~deform_mm.
  std::vector<Blob> bumps(4);
  std::vector<std::array<double, 3>> dirs(4);
  for (std::size_t i = 0; i < bumps.size(); ++i) {
    bumps[i] = {{0.4 * uni(rng), 0.4 * uni(rng), 0.4 * uni(rng)}, 0.35, 1.0};
    dirs[i] = {uni(rng), uni(rng), uni(rng)};
    double n = std::sqrt(dirs[i][0] * dirs[i][0] + dirs[i][1] * dirs[i][1] + dirs[i][2] * dirs[i][2]);
    for (auto& d : dirs[i]) d /= n;
  }
  const double half[3] = {0.5 * (p.dims[0] - 1) * p.spacing_mm, 0.5 * (p.dims[1] - 1) * p.spacing_mm,
                          0.5 * (p.dims[2] - 1) * p.spacing_mm};
  const double edge = p.spacing_mm / std::max({half[0], half[1], half[2], 1e-9});

  auto image = std::make_shared<Image>(grid);
  auto field = std::make_shared<Field>(grid);
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  parallel_for(0, nz, 1, [&](std::int64_t k0, std::int64_t k1) {
    for (std::int64_t k = k0; k < k1; ++k) {
      for (std::int64_t j = 0; j < ny; ++j)
        for (std::int64_t i = 0; i < nx; ++i) {
          auto w = grid.to_world({double(i), double(j), double(k)});
          double u[3] = {0, 0, 0};
          if (p.deform_mm != 0) {
            for (std::size_t b = 0; b < bumps.size(); ++b) {
              double d2 = 0;
              for (int a = 0; a < 3; ++a) {
                double q = w[a] / std::max(half[a], 1e-9) - bumps[b].c[a];
                d2 += q * q;
              }
              double s = p.deform_mm * std::exp(-d2 / (2 * bumps[b].r * bumps[b].r));
              for (int a = 0; a < 3; ++a) u[a] += s * dirs[b][a];
            }
          }
          double q[3];
          for (int a = 0; a < 3; ++a) q[a] = (w[a] + u[a]) / std::max(half[a], 1e-9);
          const std::int64_t v = grid.index(i, j, k);
          image->data[v] = static_cast<float>(phantom_at(q, blobs, edge));
          for (int a = 0; a < 3; ++a) field->data[3 * v + a] = static_cast<float>(u[a]);
        }
    }
  });
  ctx.check_cancelled();
  if (p.noise_sd > 0) {
    std::mt19937 noise_rng(static_cast<unsigned>(p.seed) * 7919u + 13u);
    std::normal_distribution<float> n(0.0f, static_cast<float>(p.noise_sd));
    for (auto& v : image->data) v += n(noise_rng);
  }
  return {image, field};
}

NodeType phantom_node() {
  return NodeSpec<PhantomIn, PhantomOut, PhantomParams>("image.phantom", 1)
      .doc("An analytic head-like phantom (nested soft-edged ellipsoids: skin, shell, interior, two organs, and 12 "
           "seeded Gaussian blobs), centred on the world origin. With deform_mm > 0 it is sampled at x + u(x) for a "
           "smooth seeded field u, so phantom(deform_mm=0) at x + u(x) equals the deformed phantom at x; u is "
           "output as `displacement`.")
      .output("image", &PhantomOut::image, "the phantom (deformed when deform_mm > 0)")
      .output("displacement", &PhantomOut::displacement, "the true field u: deformed(x) = undeformed(x + u(x))")
      .param("dims", &PhantomParams::dims, "vox", in_range(1, 1024), "voxels along x, y, z")
      .param("spacing_mm", &PhantomParams::spacing_mm, "mm", in_range(0.01, 100.0), "isotropic voxel spacing")
      .param("deform_mm", &PhantomParams::deform_mm, "mm", in_range(-1000.0, 1000.0), "peak deformation amplitude")
      .param("seed", &PhantomParams::seed, "", any_value(), "random seed for blobs, deformation and noise")
      .param("noise_sd", &PhantomParams::noise_sd, "intensity", at_least(0.0), "additive Gaussian noise sd")
      .check([](const PhantomParams& p) -> std::pair<std::string, std::string> {
        if (p.dims.size() != 3) return {"dims must have three values", "e.g. dims: [64, 64, 64]"};
        return {};
      })
      .run(&phantom_run);
}

}  // namespace mf::nodes::image
