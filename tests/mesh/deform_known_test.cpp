// mesh.deform_known: the known map of the level-1 routine is smooth, invertible and what the mesh says.
#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/mesh/boundary.h"
#include "nodes/mesh/deform_known.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/types/surface_measures.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

DeformKnownParams strong() {
  DeformKnownParams p;
  p.bumps = 5;
  p.amplitude_mm = 5;
  p.width_mm = 16;  // Lipschitz bound 5 x 5 x 0.607 / 16 = 0.95: as strong as the node allows
  p.rotation_deg = {10, -20, 30};
  p.scaling = {1.2, 0.8, 1.1};
  p.translation_mm = {4, -3, 2};
  p.seed = 7;
  return p;
}

std::string check(const DeformKnownParams& given) {
  const NodeType type = deform_known_node();
  std::vector<ParamValue> values;
  for (const auto& spec : type.params) {
    ParamValue v = spec.default_value;
    if (spec.name == "bumps") v = static_cast<std::int64_t>(given.bumps);
    if (spec.name == "amplitude_mm") v = given.amplitude_mm;
    if (spec.name == "width_mm") v = given.width_mm;
    if (spec.name == "scaling") v = given.scaling;
    values.push_back(v);
  }
  return type.check(values, {}).first;
}

}  // namespace

TEST_CASE("the known map moves every node by the displacement it records, and its Jacobian is det(A) det(I + grad u)", "[mesh][deform_known]") {
  const Mesh block = centred_hex_block(6, 5.0);  // 30 mm
  const auto in = std::make_shared<const Mesh>(block);
  const DeformKnownParams p = strong();
  const auto out = deform_known_run({in}, p, null_context());
  const KnownMap map = known_map(block.points, p);
  const auto& truth = out.mesh->point_data.back();
  REQUIRE(truth.name == "true_displacement");
  for (std::size_t i = 0; i < block.points.size(); ++i) {
    const auto y = map.apply(block.points[i]);
    for (int a = 0; a < 3; ++a) {
      CHECK(out.mesh->points[i][a] == y[a]);
      CHECK(truth.values[3 * i + a] == Approx(y[a] - block.points[i][a]).margin(1e-12));
    }
  }
  CHECK(out.mesh->connectivity == block.connectivity);
  CHECK(out.mesh->node_sets == block.node_sets);
  CHECK(out.stats->get("lipschitz_bound").value() == Approx(5 * 5 * std::exp(-0.5) / 16));
  // the bumps alone: u = T(x) - x with no affine
  DeformKnownParams bumps_only = p;
  bumps_only.rotation_deg = {0, 0, 0};
  bumps_only.scaling = {1, 1, 1};
  bumps_only.translation_mm = {0, 0, 0};
  const KnownMap u = known_map(block.points, bumps_only);
  for (const auto& x : block.points) {
    const auto y = u.apply(x), d = u.bump_displacement(x);
    for (int a = 0; a < 3; ++a) CHECK(y[a] == Approx(x[a] + d[a]).margin(1e-12));
  }
  CHECK(out.stats->get("max_displacement").value() > 5);
}

TEST_CASE("the bumps' gradient is the derivative of their displacement and never exceeds the Lipschitz bound", "[mesh][deform_known]") {
  const Mesh block = centred_hex_block(4, 10.0);
  const KnownMap map = known_map(block.points, strong());
  const double h = 1e-5, bound = map.lipschitz_bound();
  for (double x = -25; x <= 25; x += 5)
    for (double y = -25; y <= 25; y += 5)
      for (double z = -25; z <= 25; z += 5) {
        const Vec3 p{x, y, z};
        const Mat3 g = map.bump_gradient(p);
        double frobenius = 0;
        for (int j = 0; j < 3; ++j) {
          Vec3 lo = p, hi = p;
          lo[j] -= h, hi[j] += h;
          const auto ul = map.bump_displacement(lo), uh = map.bump_displacement(hi);
          for (int i = 0; i < 3; ++i) CHECK(g[i][j] == Approx((uh[i] - ul[i]) / (2 * h)).margin(1e-6));
        }
        for (const auto& row : g)
          for (const double v : row) frobenius += v * v;
        CHECK(std::sqrt(frobenius) <= bound);  // |grad u|_2 <= |grad u|_F <= sum of the bumps' largest gradients
      }
}

TEST_CASE("the known map is invertible: a positive Jacobian everywhere and no element of a fine block inverted", "[mesh][deform_known]") {
  const Mesh block = centred_hex_block(16, 2.5);  // 40 mm, elements smaller than the bumps
  const auto out = deform_known_run({std::make_shared<const Mesh>(block)}, strong(), null_context());
  const KnownMap map = known_map(block.points, strong());
  const double det_a = 1.2 * 0.8 * 1.1, l = map.lipschitz_bound();
  double smallest = 1e300;
  for (double x = -30; x <= 30; x += 1.5)
    for (double y = -30; y <= 30; y += 1.5)
      for (double z = -30; z <= 30; z += 1.5) smallest = std::min(smallest, map.jacobian({x, y, z}));
  CHECK(smallest >= det_a * std::pow(1 - l, 3));  // det(I + G) >= (1 - |G|)^3
  CHECK(smallest > 0);
  CHECK(out.stats->get("min_jacobian").value() > 0);
  for (const auto& q : mesh_quality(*out.mesh)) CHECK(q.min_det > 0);
}

TEST_CASE("the deformed surface is the closed boundary of the deformed mesh", "[mesh][deform_known]") {
  const Mesh block = centred_hex_block(5, 4.0);
  const auto out = deform_known_run({std::make_shared<const Mesh>(block)}, strong(), null_context());
  const auto boundary = boundary_surface(*out.mesh);
  CHECK(out.surface->points == boundary.surface.points);
  CHECK(out.surface->triangles.size() == 6u * 25 * 2);
  CHECK(open_edges(*out.surface) == 0);
  CHECK(enclosed_volume(*out.surface) > 0);  // outward
}

TEST_CASE("the same seed gives the same map, another seed another, and radial bumps point through the centre", "[mesh][deform_known]") {
  const Mesh block = centred_hex_block(4, 10.0);
  DeformKnownParams p;
  const KnownMap a = known_map(block.points, p), b = known_map(block.points, p);
  REQUIRE(a.bumps.size() == 4);
  for (std::size_t k = 0; k < a.bumps.size(); ++k) {
    CHECK(a.bumps[k].centre == b.bumps[k].centre);
    CHECK(a.bumps[k].displacement == b.bumps[k].displacement);
    CHECK(std::hypot(a.bumps[k].displacement[0], a.bumps[k].displacement[1], a.bumps[k].displacement[2]) ==
          Approx(p.amplitude_mm));
    for (int i = 0; i < 3; ++i) CHECK(std::abs(a.bumps[k].centre[i]) <= 20);  // in the bounding box
  }
  p.seed = 2;
  CHECK(known_map(block.points, p).bumps[0].centre != a.bumps[0].centre);
  p.directions = "radial";
  for (const auto& bump : known_map(block.points, p).bumps) {
    const auto& c = bump.centre;
    const auto& d = bump.displacement;
    const double cross[3] = {c[1] * d[2] - c[2] * d[1], c[2] * d[0] - c[0] * d[2], c[0] * d[1] - c[1] * d[0]};
    CHECK(std::hypot(cross[0], cross[1], cross[2]) == Approx(0).margin(1e-9));  // parallel to the centre's ray
  }
}

TEST_CASE("bumps that could fold space and malformed vectors are refused when the graph loads", "[mesh][deform_known]") {
  DeformKnownParams p;
  CHECK(check(p).empty());
  p.bumps = 10;
  p.amplitude_mm = 4;
  p.width_mm = 20;
  CHECK(check(p) == "bumps x amplitude_mm x 0.607 / width_mm = 1.21 is not below 1, so the bumps may fold space");
  p = {};
  p.scaling = {1, 1};
  CHECK(check(p) == "scaling has 2 values");
}
