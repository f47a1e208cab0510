#include "nodes/mesh/deform_known.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "nodes/mesh/boundary.h"

namespace mf::nodes::mesh {

namespace {

// exp(-1/2): the largest |grad g| of g = exp(-r^2 / (2 s^2)) is this / s, at r = s.
const double kExpHalf = std::exp(-0.5);

// Uniform in [0, 1) from the top 53 bits: std's distributions differ between standard libraries.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

double det(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// S Rz Ry Rx: rotations about x first, then y, then z, then the scaling.
Mat3 linear_part(const DeformKnownParams& p) {
  const double rad = M_PI / 180;
  const double cx = std::cos(p.rotation_deg[0] * rad), sx = std::sin(p.rotation_deg[0] * rad);
  const double cy = std::cos(p.rotation_deg[1] * rad), sy = std::sin(p.rotation_deg[1] * rad);
  const double cz = std::cos(p.rotation_deg[2] * rad), sz = std::sin(p.rotation_deg[2] * rad);
  const Mat3 rx{{{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}}}, ry{{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}}},
      rz{{{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}}};
  const Mat3 s{{{p.scaling[0], 0, 0}, {0, p.scaling[1], 0}, {0, 0, p.scaling[2]}}};
  return multiply(s, multiply(rz, multiply(ry, rx)));
}

}  // namespace

Vec3 KnownMap::bump_displacement(const Vec3& x) const {
  Vec3 u{0, 0, 0};
  for (const auto& b : bumps) {
    const double r2 = std::pow(x[0] - b.centre[0], 2) + std::pow(x[1] - b.centre[1], 2) + std::pow(x[2] - b.centre[2], 2);
    const double g = std::exp(-0.5 * r2 / (b.sigma * b.sigma));
    for (int a = 0; a < 3; ++a) u[a] += b.displacement[a] * g;
  }
  return u;
}

Mat3 KnownMap::bump_gradient(const Vec3& x) const {
  Mat3 grad{};
  for (const auto& b : bumps) {
    const Vec3 r{x[0] - b.centre[0], x[1] - b.centre[1], x[2] - b.centre[2]};
    const double s2 = b.sigma * b.sigma;
    const double g = std::exp(-0.5 * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) / s2);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) grad[i][j] -= b.displacement[i] * g * r[j] / s2;
  }
  return grad;
}

Vec3 KnownMap::apply(const Vec3& x) const {
  const Vec3 u = bump_displacement(x);
  const Vec3 d{x[0] + u[0] - centre[0], x[1] + u[1] - centre[1], x[2] + u[2] - centre[2]};
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = centre[i] + translation[i] + linear[i][0] * d[0] + linear[i][1] * d[1] + linear[i][2] * d[2];
  return y;
}

double KnownMap::jacobian(const Vec3& x) const {
  Mat3 g = bump_gradient(x);
  for (int i = 0; i < 3; ++i) g[i][i] += 1;
  return det(linear) * det(g);
}

double KnownMap::lipschitz_bound() const {
  double l = 0;
  for (const auto& b : bumps) l += std::hypot(b.displacement[0], b.displacement[1], b.displacement[2]) * kExpHalf / b.sigma;
  return l;
}

KnownMap known_map(const std::vector<Vec3>& points, const DeformKnownParams& p) {
  Vec3 lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto& x : points)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
  KnownMap f;
  for (int a = 0; a < 3; ++a) f.centre[a] = 0.5 * (lo[a] + hi[a]), f.translation[a] = p.translation_mm[a];
  f.linear = linear_part(p);
  std::mt19937_64 rng(static_cast<std::uint64_t>(p.seed) * 0x9E3779B97F4A7C15ull + 1);
  for (int k = 0; k < p.bumps; ++k) {
    GaussianBump b;
    for (int a = 0; a < 3; ++a) b.centre[a] = lo[a] + uniform(rng) * (hi[a] - lo[a]);
    const double z = 2 * uniform(rng) - 1, phi = 2 * M_PI * uniform(rng), rho = std::sqrt(1 - z * z);
    const double sign = uniform(rng) < 0.5 ? -1.0 : 1.0;
    Vec3 d{rho * std::cos(phi), rho * std::sin(phi), z};
    if (p.directions == "radial") {
      const Vec3 r{b.centre[0] - f.centre[0], b.centre[1] - f.centre[1], b.centre[2] - f.centre[2]};
      const double len = std::hypot(r[0], r[1], r[2]);
      if (len > 0) d = {sign * r[0] / len, sign * r[1] / len, sign * r[2] / len};
    }
    for (int a = 0; a < 3; ++a) b.displacement[a] = p.amplitude_mm * d[a];
    b.sigma = p.width_mm;
    f.bumps.push_back(b);
  }
  return f;
}

DeformKnownOut deform_known_run(const DeformKnownIn& in, const DeformKnownParams& p, const Context& ctx) {
  if (in.mesh->points.empty()) throw Error("the mesh has no nodes", "give a volume mesh");
  const KnownMap map = known_map(in.mesh->points, p);
  auto mesh = std::make_shared<Mesh>(*in.mesh);
  const auto n = static_cast<std::int64_t>(mesh->points.size());
  DataArray truth{"true_displacement", 3, std::vector<double>(3 * static_cast<std::size_t>(n))};
  std::vector<double> jac(static_cast<std::size_t>(n));
  parallel_for(0, n, 512, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t i = lo; i < hi; ++i) {
      const auto& x = in.mesh->points[i];
      mesh->points[i] = map.apply(x);
      for (int a = 0; a < 3; ++a) truth.values[3 * i + a] = mesh->points[i][a] - x[a];
      jac[i] = map.jacobian(x);
    }
  });
  ctx.check_cancelled();
  double largest = 0, sum = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const double d = std::hypot(truth.values[3 * i], truth.values[3 * i + 1], truth.values[3 * i + 2]);
    largest = std::max(largest, d);
    sum += d;
  }
  auto& pd = mesh->point_data;
  pd.erase(std::remove_if(pd.begin(), pd.end(), [](const DataArray& a) { return a.name == "true_displacement"; }), pd.end());
  pd.push_back(std::move(truth));

  auto surface = std::make_shared<Surface>(boundary_surface(*mesh).surface);
  auto stats = std::make_shared<Scalars>();
  stats->set("max_displacement", largest, "mm")
      .set("mean_displacement", sum / static_cast<double>(n), "mm")
      .set("lipschitz_bound", map.lipschitz_bound())
      .set("min_jacobian", *std::min_element(jac.begin(), jac.end()))
      .set("surface_triangles", static_cast<double>(surface->triangles.size()));
  return {mesh, surface, stats};
}

NodeType deform_known_node() {
  return NodeSpec<DeformKnownIn, DeformKnownOut, DeformKnownParams>("mesh.deform_known", 1)
      .doc("Moves every node x to T(x) = c + A (x + u(x) - c) + t: u a seeded sum of Gaussian bumps with Lipschitz "
           "bound below 1, A a rotation and scaling about the bounding box's centre c; smooth and invertible. A known "
           "truth for the level-1 routine, whose deformed boundary plays the patient's surface.")
      .input("mesh", &DeformKnownIn::mesh, "mesh to deform, world mm")
      .output("mesh", &DeformKnownOut::mesh, "the deformed mesh; point data true_displacement (T(x) - x, mm), topology kept")
      .output("surface", &DeformKnownOut::surface, "the deformed mesh's boundary, triangles, outward")
      .output("stats", &DeformKnownOut::stats,
              "max_displacement, mean_displacement (mm), lipschitz_bound (of u), min_jacobian (smallest det dT/dx at "
              "the nodes), surface_triangles")
      .param("bumps", &DeformKnownParams::bumps, "", in_range(0, 64), "Gaussian bumps summed")
      .param("amplitude_mm", &DeformKnownParams::amplitude_mm, "mm", at_least(0.0), "peak displacement of each bump")
      .param("width_mm", &DeformKnownParams::width_mm, "mm", at_least(0.1), "Gaussian sd of each bump")
      .choice("directions", &DeformKnownParams::directions, {"random", "radial"},
              "random: uniform on the sphere; radial: along the line from c through the bump's centre, outward or "
              "inward (a swelling or a dent)")
      .param("rotation_deg", &DeformKnownParams::rotation_deg, "deg", in_range(-90, 90), "rotation about x, then y, then z")
      .param("scaling", &DeformKnownParams::scaling, "", in_range(0.1, 10), "scale factors along x, y, z")
      .param("translation_mm", &DeformKnownParams::translation_mm, "mm", any_value(), "translation after the rest")
      .param("seed", &DeformKnownParams::seed, "", any_value(), "chooses the bumps' centres (in the mesh's bounding box) and directions")
      .check([](const DeformKnownParams& p) -> std::pair<std::string, std::string> {
        for (const auto* v : {&p.rotation_deg, &p.scaling, &p.translation_mm})
          if (v->size() != 3) {
            const char* name = v == &p.rotation_deg ? "rotation_deg" : v == &p.scaling ? "scaling" : "translation_mm";
            return {std::string(name) + " has " + std::to_string(v->size()) + " values", "give three, for x, y and z"};
          }
        const double lipschitz = p.bumps * p.amplitude_mm * kExpHalf / p.width_mm;
        if (lipschitz < 1) return {"", ""};
        std::ostringstream s;
        s.precision(3);
        s << "bumps x amplitude_mm x 0.607 / width_mm = " << lipschitz << " is not below 1, so the bumps may fold space";
        return {s.str(), "lower amplitude_mm or bumps, or raise width_mm (the map is invertible below 1)"};
      })
      .run(&deform_known_run);
}

}  // namespace mf::nodes::mesh
