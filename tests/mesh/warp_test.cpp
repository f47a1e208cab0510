// Tests of nodes/mesh/warp: exact and field sampling, nodes outside the domain, topology kept.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/error.h"
#include "nodes/mesh/warp.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

using Point = std::array<double, 3>;

// The fixed grid the transforms below were "estimated on": 1 mm voxels, x in [-20, 20], y in [-15, 15],
// z in [-10, 10] (voxel centres).
Grid domain_grid() {
  Grid g;
  g.dims = {41, 31, 21};
  g.origin = {-20, -15, -10};
  return g;
}

// A mesh of tetrahedra on seeded random nodes in the box [-half, half], with a set and data arrays.
Mesh random_mesh(std::size_t nodes, const Point& half, unsigned seed) {
  std::mt19937 rng(seed);
  Mesh m;
  for (std::size_t n = 0; n < nodes; ++n) {
    Point x;
    for (int a = 0; a < 3; ++a) x[a] = std::uniform_real_distribution<double>(-half[a], half[a])(rng);
    m.points.push_back(x);
  }
  for (std::int64_t c = 0; c + 3 < static_cast<std::int64_t>(nodes); c += 4) m.add_cell(CellType::Tetra, {c, c + 1, c + 2, c + 3});
  m.node_sets["first"] = {0, 1, 2};
  m.element_sets["all"] = {0};
  m.point_data.push_back({"id", 1, {}});
  for (std::size_t n = 0; n < nodes; ++n) m.point_data[0].values.push_back(static_cast<double>(n));
  m.cell_data.push_back({"material", 1, std::vector<double>(m.cell_count(), 3.0)});
  return m;
}

std::shared_ptr<Transform> with_domain(std::shared_ptr<Transform> t) {
  t->domain = domain_grid();
  return t;
}

const std::array<double, 16> kAffine = {1.1, 0.05, -0.02, 3.0, -0.04, 0.95, 0.1, -2.0, 0.03, -0.06, 1.02, 1.5, 0, 0, 0, 1};

Point affine_by_hand(const Point& x) {
  Point y;
  for (int r = 0; r < 3; ++r) y[r] = kAffine[4 * r] * x[0] + kAffine[4 * r + 1] * x[1] + kAffine[4 * r + 2] * x[2] + kAffine[4 * r + 3];
  return y;
}

// A smooth FFD as registration makes them: control points every 20 mm, seeded coefficients of up to 3 mm.
std::shared_ptr<Transform> smooth_bspline(unsigned seed) {
  Grid lattice;
  lattice.dims = {6, 5, 4};
  lattice.spacing = {20, 20, 20};
  lattice.origin = {-50, -40, -30};
  auto b = std::make_shared<BSplineField>(lattice);
  std::mt19937 rng(seed);
  for (auto& c : b->coefficients) c = std::uniform_real_distribution<double>(-3, 3)(rng);
  auto t = Transform().prepend(TransformElement::ffd(b))->append(TransformElement::affine(kAffine));
  return with_domain(t);
}

double distance(const Point& a, const Point& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

std::string error_of(const WarpIn& in, const WarpParams& p) {
  try {
    warp_run(in, p, null_context());
  } catch (const Error& e) {
    return std::string(e.what()) + "\nhelp: " + e.help();
  }
  return "no error";
}

}  // namespace

TEST_CASE("mesh.warp by an affine moves every node to the affine image and keeps the topology and data", "[mesh][warp]") {
  const auto mesh = std::make_shared<Mesh>(random_mesh(40, {19, 14, 9}, 1));
  for (const char* sampling : {"exact", "field"}) {
    INFO(sampling);
    const auto out = warp_run({mesh, with_domain(Transform::affine(kAffine))}, {sampling, "error"}, null_context());
    REQUIRE(out.mesh->points.size() == mesh->points.size());
    double largest = 0;
    for (std::size_t n = 0; n < mesh->points.size(); ++n) {
      const auto expected = affine_by_hand(mesh->points[n]);
      // exact: to rounding; field: trilinear interpolation reproduces an affine, up to the float32 field
      CHECK(distance(out.mesh->points[n], expected) < (sampling[0] == 'e' ? 1e-12 : 1e-4));
      largest = std::max(largest, distance(mesh->points[n], expected));
    }
    CHECK(out.mesh->connectivity == mesh->connectivity);
    CHECK(out.mesh->cell_types == mesh->cell_types);
    CHECK(out.mesh->node_sets == mesh->node_sets);
    CHECK(out.mesh->element_sets == mesh->element_sets);
    CHECK(out.mesh->point_data[0].values == mesh->point_data[0].values);
    CHECK(out.mesh->cell_data[0].values == mesh->cell_data[0].values);
    CHECK(out.stats->get("nodes_moved").value() == 40);
    CHECK(out.stats->get("nodes_outside").value() == 0);
    CHECK(out.stats->get("max_displacement").value() == Approx(largest).epsilon(1e-5));
    CHECK(out.stats->get("mean_displacement").value() > 0);
  }
}

TEST_CASE("mesh.warp's field sampling agrees with the exact chain to 0.01 mm for a smooth B-spline", "[mesh][warp]") {
  const auto mesh = std::make_shared<Mesh>(random_mesh(2000, {20.4, 15.4, 10.4}, 2));  // reaches the outer half-voxel
  const auto t = smooth_bspline(3);
  const auto exact = warp_run({mesh, t}, {"exact", "error"}, null_context());
  const auto field = warp_run({mesh, t}, {"field", "error"}, null_context());
  double worst = 0;
  for (std::size_t n = 0; n < mesh->points.size(); ++n) {
    CHECK(distance(exact.mesh->points[n], t->apply(mesh->points[n])) < 1e-12);
    worst = std::max(worst, distance(exact.mesh->points[n], field.mesh->points[n]));
  }
  CHECK(worst < 0.01);
  CHECK(worst > 1e-6);  // the field path really interpolates
  CHECK(exact.stats->get("max_displacement").value() > 1.0);
}

TEST_CASE("mesh.warp's field sampling is the trilinear interpolation of transform.to_field on the domain", "[mesh][warp]") {
  const auto mesh = std::make_shared<Mesh>(random_mesh(500, {19.9, 14.9, 9.9}, 10));  // within the voxel centres
  const auto t = smooth_bspline(11);
  const auto dense = t->to_field(*t->domain);
  const auto out = warp_run({mesh, t}, {"field", "error"}, null_context());
  for (std::size_t n = 0; n < mesh->points.size(); ++n) {
    const auto& x = mesh->points[n];
    const auto u = sample_displacement(*dense, x);
    CHECK(distance(out.mesh->points[n], {x[0] + u[0], x[1] + u[1], x[2] + u[2]}) < 1e-9);
  }
}

TEST_CASE("mesh.warp's field sampling needs the transform's domain grid", "[mesh][warp]") {
  const auto mesh = std::make_shared<Mesh>(random_mesh(8, {5, 5, 5}, 4));
  CHECK(error_of({mesh, Transform::affine(kAffine)}, {"field", "error"}) ==
        "sampling: field needs the grid the transform was estimated on, and this transform has none\n"
        "help: use sampling: exact (the default), or a transform from a registration node (register.affine, "
        "register.ffd_level, register.elastix record their fixed grid)");
  // exact sampling without a domain checks no field of view
  const auto out = warp_run({mesh, Transform::affine(kAffine)}, {"exact", "error"}, null_context());
  CHECK(out.stats->get("nodes_outside").value() == 0);
}

TEST_CASE("mesh.warp names the nodes outside the domain, or keeps them moved by the exact chain", "[mesh][warp]") {
  auto m = random_mesh(12, {10, 10, 5}, 5);
  m.points[3] = {20.6, 0, 0};  // beyond the outer half-voxel in x
  m.points[7] = {0, -16, 2};
  m.points[9] = {20.5, 15.5, 10.5};  // on the extent's corner: inside
  const auto mesh = std::make_shared<Mesh>(m);
  const auto t = smooth_bspline(6);
  CHECK(error_of({mesh, t}, {"exact", "error"}) ==
        "2 of 12 mesh nodes are outside the transform's domain (41x31x21 @ 1x1x1 mm); the first is node 3 (0-based) "
        "at (20.6, 0, 0) mm\n"
        "help: align the mesh to the atlas (fixed) image first, or set outside: keep to move these nodes with the "
        "exact transform anyway");
  for (const char* sampling : {"exact", "field"}) {
    INFO(sampling);
    const auto out = warp_run({mesh, t}, {sampling, "keep"}, null_context());
    CHECK(out.stats->get("nodes_outside").value() == 2);
    CHECK(out.stats->get("nodes_moved").value() == 12);
    CHECK(distance(out.mesh->points[3], t->apply(m.points[3])) < 1e-12);
    CHECK(distance(out.mesh->points[7], t->apply(m.points[7])) < 1e-12);
    CHECK(distance(out.mesh->points[9], t->apply(m.points[9])) < 0.01);
  }
}

TEST_CASE("mesh.warp says when a mesh outside the domain looks like it is in metres", "[mesh][warp]") {
  auto m = random_mesh(8, {5, 5, 5}, 7);
  m.points[0] = {30, 0, 0};
  const auto text = error_of({std::make_shared<Mesh>(m), smooth_bspline(8)}, {"exact", "error"});
  CHECK(text.find("1 of 8 mesh nodes are outside") == 0);
  CHECK(text.find("help: align the mesh") != std::string::npos);  // a mesh tens of mm across is not in metres

  // A mesh 0.1 across is refused in every mode, inside the domain or not: a mesh in metres.
  auto tiny = random_mesh(8, {0.05, 0.05, 0.05}, 9);
  for (const char* outside : {"error", "keep"}) {
    const auto inside = error_of({std::make_shared<Mesh>(tiny), smooth_bspline(8)}, {"exact", outside});
    CHECK(inside.find("the mesh does not fit the transform's domain") == 0);
    CHECK(inside.find("x smaller than the domain") != std::string::npos);
    CHECK(inside.find("help: a mesh in metres? read it with options: {units: m}") != std::string::npos);
  }
}

TEST_CASE("mesh.warp refuses a mesh wholly outside the domain even when asked to keep outside nodes", "[mesh][warp]") {
  auto m = random_mesh(8, {5, 5, 5}, 7);
  for (auto& x : m.points) x[0] += 200;
  const auto text = error_of({std::make_shared<Mesh>(m), smooth_bspline(8)}, {"exact", "keep"});
  CHECK(text.find("all 8 mesh nodes are outside the transform's domain") == 0);
  CHECK(text.find("help: the mesh and the atlas (fixed) image are not in one frame") != std::string::npos);
}

TEST_CASE("nodes_outside uses the grid's extent, half a voxel beyond the outer voxel centres", "[mesh][warp]") {
  const Grid g = domain_grid();
  const std::vector<Point> points = {{-20.5, 0, 0}, {-20.51, 0, 0}, {20.5, 15.5, 10.5}, {0, 15.51, 0}, {0, 0, -10.49}};
  CHECK(nodes_outside(points, g) == std::vector<std::size_t>{1, 3});
}
