#include "nodes/mesh/phantom.h"

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <tuple>

#include "nodes/mesh/jacobian.h"

namespace mf::nodes::mesh {

namespace {

using Point = std::array<double, 3>;

// Half the inner cube's edge, as a fraction of the radius: the shell is about as thick as the cube is wide.
constexpr double kInnerHalf = 0.5;

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Seeded unit vectors, uniform on the sphere (the same on every platform).
std::vector<Point> lobe_directions(int count, int seed) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 0xD1B54A32D192ED03ull + 7);
  std::vector<Point> out;
  for (int l = 0; l < count; ++l) {
    const double z = 2 * uniform(rng) - 1, phi = 2 * M_PI * uniform(rng), rho = std::sqrt(1 - z * z);
    out.push_back({rho * std::cos(phi), rho * std::sin(phi), z});
  }
  return out;
}

// Builds the "O-grid" (a cube inside six shell blocks, one per face) on one integer lattice: inner node
// (i, j, k) in [0, n]^3, shell node (i, j, k, l) with (i, j, k) on the cube's surface and layer l in 1..m
// (layer 0 is the inner cube's surface). A single mapped cube would put three boundary edges of each
// corner element in the sphere's tangent plane (a flat element); here every shell element has a radial edge.
class OGrid {
 public:
  OGrid(const MeshPhantomParams& p) : p_(p), n_(p.cells), m_(p.layers), dirs_(lobe_directions(p.lobes, p.seed)) {}

  std::shared_ptr<Mesh> build() {
    mesh_ = std::make_shared<Mesh>();
    for (int k = 0; k < n_; ++k)
      for (int j = 0; j < n_; ++j)
        for (int i = 0; i < n_; ++i) {
          std::array<std::int64_t, 8> v;
          for (int c = 0; c < 8; ++c) v[c] = node(i + kCorner[c][0], j + kCorner[c][1], k + kCorner[c][2], 0);
          add_hex(v);
        }
    // Each face: its fixed axis, the value there (0 or n), the two axes spanning it.
    for (int axis = 0; axis < 3; ++axis)
      for (const int side : {0, n_})
        for (int b = 0; b < n_; ++b)
          for (int a = 0; a < n_; ++a)
            for (int l = 0; l < m_; ++l) {
              const int u = (axis + 1) % 3, w = (axis + 2) % 3;
              std::array<std::int64_t, 8> v;
              const int quad[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
              for (int c = 0; c < 8; ++c) {
                std::array<int, 3> ijk{};
                ijk[axis] = side;
                ijk[u] = quad[c % 4][0];
                ijk[w] = quad[c % 4][1];
                v[c] = node(ijk[0], ijk[1], ijk[2], l + c / 4);
              }
              add_hex(v);
            }
    return mesh_;
  }

 private:
  static constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

  // The radius along unit direction d: the superellipsoid |x|^e + |y|^e + |z|^e = 1 (e = 2: the sphere;
  // larger: flatter faces and sharper edges), scaled by the lobes.
  double radius_factor(const Point& d) const {
    const double e = p_.exponent;
    double f = std::pow(std::pow(std::abs(d[0]), e) + std::pow(std::abs(d[1]), e) + std::pow(std::abs(d[2]), e), -1 / e);
    for (int l = 0; l < p_.lobes; ++l) {
      const double cosine = d[0] * dirs_[l][0] + d[1] * dirs_[l][1] + d[2] * dirs_[l][2];
      f *= 1 + (l % 2 == 0 ? 1.0 : -0.6) * p_.lobe_height * std::exp(-(1 - cosine) / (p_.lobe_width * p_.lobe_width));
    }
    return f;
  }

  // The O-grid: inner node = kInnerHalf x the cube halfway rounded towards the ball (so its corners do
  // not crowd the surface); shell layer l lies l/m of the way on the straight line from its inner-cube
  // point to its surface point, the ball's point s scaled along itself by the superellipsoid and the lobes.
  // The inner cube is left unscaled: every shell line runs outward in the inner cube's angular order, so
  // neighbouring lines do not cross and the shell's elements stay valid however sharp the lobes.
  Point position(int i, int j, int k, int l) const {
    const Point c{2.0 * i / n_ - 1, 2.0 * j / n_ - 1, 2.0 * k / n_ - 1};
    const Point s = cube_to_ball(c);
    Point x;
    for (int a = 0; a < 3; ++a) x[a] = kInnerHalf * 0.5 * (c[a] + s[a]);
    if (l > 0) {
      const double r = std::hypot(s[0], s[1], s[2]), f = radius_factor({s[0] / r, s[1] / r, s[2] / r});
      const double t = static_cast<double>(l) / m_;
      for (int a = 0; a < 3; ++a) x[a] = (1 - t) * x[a] + t * f * s[a];
    }
    return bend({p_.radii_mm[0] * x[0], p_.radii_mm[1] * x[1], p_.radii_mm[2] * x[2]});
  }

  // The x axis bent onto a circle of radius R in the x-y plane, the bend's centre at (0, R): (x, y) ->
  // ((R - y) sin(x / R), R - (R - y) cos(x / R)). Its Jacobian determinant is (R - y) / R > 0 for y < R,
  // so it keeps elements valid; it gives the shape a curved axis, which a rotation cannot mimic.
  Point bend(const Point& x) const {
    if (p_.bend_deg == 0) return x;
    const double radius = 2 * p_.radii_mm[0] / (p_.bend_deg * M_PI / 180), a = x[0] / radius;
    if (x[1] >= radius) {
      std::ostringstream s;
      s.precision(4);
      s << "bend_deg " << p_.bend_deg << " bends the mesh around a centre inside it (" << radius
        << " mm from the axis; the mesh reaches " << x[1] << " mm)";
      throw Error(s.str(), "lower bend_deg or lobe_height, or raise radii_mm[0] over radii_mm[1]");
    }
    return {(radius - x[1]) * std::sin(a), radius - (radius - x[1]) * std::cos(a), x[2]};
  }

  std::int64_t node(int i, int j, int k, int l) {
    const auto [it, fresh] = ids_.try_emplace(std::make_tuple(i, j, k, l), static_cast<std::int64_t>(mesh_->points.size()));
    if (fresh) mesh_->points.push_back(position(i, j, k, l));
    return it->second;
  }

  // VTK order wants the bottom quad counter-clockwise seen from the top: mirror the element if it is not.
  void add_hex(std::array<std::int64_t, 8> v) {
    std::array<Point3, 8> x;
    for (int c = 0; c < 8; ++c) x[c] = mesh_->points[v[c]];
    const double det = element_volume(CellType::Hexahedron, x);
    if (det < 0) std::swap(v[1], v[3]), std::swap(v[5], v[7]);
    mesh_->add_cell(CellType::Hexahedron, {v.begin(), v.end()});
  }

  const MeshPhantomParams& p_;
  const int n_, m_;
  const std::vector<Point> dirs_;
  std::shared_ptr<Mesh> mesh_;
  std::map<std::tuple<int, int, int, int>, std::int64_t> ids_;
};

}  // namespace

Point cube_to_ball(const Point& c) {
  const double x2 = c[0] * c[0], y2 = c[1] * c[1], z2 = c[2] * c[2];
  return {c[0] * std::sqrt(1 - y2 / 2 - z2 / 2 + y2 * z2 / 3), c[1] * std::sqrt(1 - z2 / 2 - x2 / 2 + z2 * x2 / 3),
          c[2] * std::sqrt(1 - x2 / 2 - y2 / 2 + x2 * y2 / 3)};
}

MeshPhantomOut mesh_phantom_run(const MeshPhantomIn&, const MeshPhantomParams& p, const Context&) {
  auto mesh = OGrid(p).build();
  auto stats = std::make_shared<Scalars>();
  stats->set("nodes", static_cast<double>(mesh->points.size())).set("elements", static_cast<double>(mesh->cell_count()));
  return {mesh, stats};
}

NodeType mesh_phantom_node() {
  return NodeSpec<MeshPhantomIn, MeshPhantomOut, MeshPhantomParams>("mesh.phantom", 1)
      .doc("A hexahedral mesh of a superellipsoid with seeded bulges and dents, scaled by its semi-axes and bent: an "
           "inner cube inside six shell blocks that reach the surface (an O-grid). An atlas mesh for the level-1 demo.")
      .output("mesh", &MeshPhantomOut::mesh, "cells^3 + 6 cells^2 layers hexahedra, world mm, centred on the origin")
      .output("stats", &MeshPhantomOut::stats, "nodes, elements")
      .param("cells", &MeshPhantomParams::cells, "", in_range(1, 200),
             "hexahedra along each edge of the inner cube and of each shell face")
      .param("layers", &MeshPhantomParams::layers, "", in_range(1, 200), "hexahedra through the shell")
      .param("radii_mm", &MeshPhantomParams::radii_mm, "mm", at_least(0.001), "semi-axes along x, y, z (before the bend)")
      .param("lobes", &MeshPhantomParams::lobes, "", in_range(0, 32), "lobes: even-numbered bulge, odd-numbered dent")
      .param("lobe_height", &MeshPhantomParams::lobe_height, "", in_range(0.0, 1.0),
             "a bulge's relative radius change at its centre (a dent's: -0.6x this)")
      .param("lobe_width", &MeshPhantomParams::lobe_width, "rad", in_range(0.05, 3.0), "angular sd of a lobe")
      .param("exponent", &MeshPhantomParams::exponent, "", in_range(2.0, 10.0),
             "superellipsoid exponent: 2 an ellipsoid, larger a box with rounded edges")
      .param("bend_deg", &MeshPhantomParams::bend_deg, "deg", in_range(0.0, 180.0),
             "the x axis bent in the x-y plane by this angle from end to end (0: straight)")
      .param("seed", &MeshPhantomParams::seed, "", any_value(), "chooses the lobe directions")
      .check([](const MeshPhantomParams& p) -> std::pair<std::string, std::string> {
        if (p.radii_mm.size() != 3)
          return {"radii_mm has " + std::to_string(p.radii_mm.size()) + " values", "give three semi-axes [x, y, z] in mm"};
        return {"", ""};
      })
      .run(&mesh_phantom_run);
}

}  // namespace mf::nodes::mesh
