#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "framework/bytes.h"
#include "framework/error.h"
#include "nodes/types/transform.h"

using mf::BSplineField;
using mf::Grid;
using mf::Transform;
using mf::TransformElement;
using Point = std::array<double, 3>;

namespace {

Grid oblique_grid(std::array<std::int64_t, 3> dims, std::array<double, 3> spacing) {
  Grid g;
  g.dims = dims;
  g.spacing = spacing;
  g.origin = {-12.5, 7.0, 3.25};
  const double c = std::cos(0.3), s = std::sin(0.3);  // rotated about z
  g.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  return g;
}

std::shared_ptr<BSplineField> random_ffd(const Grid& lattice, double max_fraction_of_spacing, unsigned seed) {
  auto b = std::make_shared<BSplineField>(lattice);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < b->coefficients.size(); ++i) {
    const double s = lattice.spacing[i % 3];
    std::uniform_real_distribution<double> u(-max_fraction_of_spacing * s, max_fraction_of_spacing * s);
    b->coefficients[i] = u(rng);
  }
  return b;
}

// The tensor-product sum written out over every control point, with the basis from its definition.
Point brute_force_displacement(const BSplineField& b, const Point& x) {
  auto basis = [](double t) {
    t = std::abs(t);
    if (t < 1) return (4 - 6 * t * t + 3 * t * t * t) / 6;
    if (t < 2) return (2 - t) * (2 - t) * (2 - t) / 6;
    return 0.0;
  };
  const auto t = b.lattice.to_index(x);
  Point u{0, 0, 0};
  const auto& d = b.lattice.dims;
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      for (std::int64_t i = 0; i < d[0]; ++i) {
        const double w = basis(t[0] - i) * basis(t[1] - j) * basis(t[2] - k);
        for (int a = 0; a < 3; ++a) u[a] += w * b.coefficients[3 * b.lattice.index(i, j, k) + a];
      }
  return u;
}

double det3(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

std::array<double, 16> affine_example() {
  return {1.1, 0.05, -0.02, 3.0, -0.04, 0.95, 0.1, -2.0, 0.03, -0.06, 1.02, 5.5, 0, 0, 0, 1};
}

std::array<double, 16> inverse_of(const std::array<double, 16>& m) {
  // Closed-form inverse of [A t; 0 1] for the test's own check.
  const std::array<double, 9> a{m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
  const double det = det3(a);
  std::array<double, 9> inv{(a[4] * a[8] - a[5] * a[7]) / det, (a[2] * a[7] - a[1] * a[8]) / det,
                            (a[1] * a[5] - a[2] * a[4]) / det, (a[5] * a[6] - a[3] * a[8]) / det,
                            (a[0] * a[8] - a[2] * a[6]) / det, (a[2] * a[3] - a[0] * a[5]) / det,
                            (a[3] * a[7] - a[4] * a[6]) / det, (a[1] * a[6] - a[0] * a[7]) / det,
                            (a[0] * a[4] - a[1] * a[3]) / det};
  const double t[3] = {m[3], m[7], m[11]};
  std::array<double, 16> out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = inv[3 * r + c];
    out[4 * r + 3] = -(inv[3 * r] * t[0] + inv[3 * r + 1] * t[1] + inv[3 * r + 2] * t[2]);
  }
  out[15] = 1;
  return out;
}

void check_close(const Point& a, const Point& b, double tol) {
  for (int i = 0; i < 3; ++i) CHECK(a[i] == Approx(b[i]).margin(tol));
}

std::shared_ptr<const Transform> round_trip(const Transform& t) {
  mf::ByteWriter w;
  t.encode(w);
  mf::ByteReader r(w.buffer());
  return std::static_pointer_cast<const Transform>(Transform::decode(r));
}

}  // namespace

TEST_CASE("an empty transform is the identity, with an identity Jacobian") {
  Transform t;
  const Point x{1.5, -2.0, 30.0};
  CHECK(t.apply(x) == x);
  std::array<double, 9> j;
  CHECK(t.apply_with_jacobian(x, j) == x);
  CHECK(j == std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1});
}

TEST_CASE("an affine followed by its inverse returns every point") {
  const auto a = affine_example();
  auto t = Transform::affine(a)->append(TransformElement::affine(inverse_of(a)));
  for (const Point& x : {Point{0, 0, 0}, Point{10, -20, 5}, Point{-3.3, 7.7, 100}}) check_close(t->apply(x), x, 1e-9);
}

TEST_CASE("the B-spline element equals the brute-force tensor-product sum, inside and beyond its lattice") {
  const Grid lattice = oblique_grid({7, 6, 5}, {10, 12, 9});
  const auto b = random_ffd(lattice, 0.4, 3);
  const mf::IndexMap map(lattice);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.5, 8.5);  // lattice indices, including 2.5 spacings outside
  for (int n = 0; n < 200; ++n) {
    const Point x = lattice.to_world({u(rng), u(rng) * 5 / 6, u(rng) * 4 / 6});
    check_close(b->displacement(map, x), brute_force_displacement(*b, x), 1e-9);
  }
  // Two spacings beyond the last control point the support has ended.
  check_close(b->displacement(map, lattice.to_world({8.01, 2, 2})), {0, 0, 0}, 0);
}

TEST_CASE("the B-spline sampled on a whole grid by separable passes equals pointwise evaluation") {
  // A grid of the lattice's orientation reaching 2.5 spacings beyond it (where u fades to 0), a 2D
  // lattice, and a grid of another orientation (the pointwise fallback).
  struct Case {
    Grid lattice, grid;
  };
  std::vector<Case> cases;
  Grid grid = oblique_grid({31, 27, 23}, {3.1, 2.9, 2.6});
  const Grid lattice = oblique_grid({7, 6, 5}, {10, 12, 9});
  grid.origin = lattice.to_world({-2.5, -2.5, -2.5});
  cases.push_back({lattice, grid});
  Grid flat_lattice = lattice, flat_grid = grid;
  flat_lattice.dims[2] = 1, flat_grid.dims[2] = 1;
  cases.push_back({flat_lattice, flat_grid});
  Grid turned = grid;
  turned.direction = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  cases.push_back({lattice, turned});
  for (const auto& c : cases) {
    const auto b = random_ffd(c.lattice, 0.4, 13);
    const mf::IndexMap map(c.lattice);
    const std::vector<float> u = b->on_grid(c.grid);
    REQUIRE(u.size() == 3 * static_cast<std::size_t>(c.grid.voxel_count()));
    double worst = 0, largest = 0;
    for (std::int64_t v = 0; v < c.grid.voxel_count(); ++v) {
      const auto x = c.grid.to_world({double(v % c.grid.dims[0]), double((v / c.grid.dims[0]) % c.grid.dims[1]),
                                      double(v / (c.grid.dims[0] * c.grid.dims[1]))});
      const auto e = b->displacement(map, x);
      for (int a = 0; a < 3; ++a) {
        worst = std::max(worst, std::abs(e[a] - u[3 * v + a]));
        largest = std::max(largest, std::abs(e[a]));
      }
    }
    CHECK(largest > 1.0);  // the field is not trivially zero
    CHECK(worst < 1e-5);   // float storage
  }
}

TEST_CASE("the B-spline gradient matches central differences of the displacement") {
  const Grid lattice = oblique_grid({6, 6, 6}, {8, 8, 8});
  const auto b = random_ffd(lattice, 0.4, 5);
  const mf::IndexMap map(lattice);
  const Point x = lattice.to_world({2.3, 2.7, 3.1});
  std::array<double, 9> g;
  b->displacement_and_gradient(map, x, g);
  const double h = 1e-4;
  for (int c = 0; c < 3; ++c) {
    Point xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    const auto up = b->displacement(map, xp), um = b->displacement(map, xm);
    for (int r = 0; r < 3; ++r) CHECK(g[3 * r + c] == Approx((up[r] - um[r]) / (2 * h)).margin(1e-6));
  }
}

TEST_CASE("every elementary FFD with coefficients within 0.4 spacing has a positive Jacobian, and so has their composition") {
  const Grid lattice = oblique_grid({8, 8, 8}, {10, 10, 10});
  auto chain = std::make_shared<Transform>();
  double min_single = 1e9, min_chain = 1e9;
  for (unsigned level = 0; level < 4; ++level) {
    const auto b = random_ffd(lattice, 0.4, 100 + level);
    const auto single = Transform().prepend(TransformElement::ffd(b));
    chain = chain->prepend(TransformElement::ffd(b));
    std::mt19937 rng(level);
    std::uniform_real_distribution<double> u(1.0, 6.0);
    for (int n = 0; n < 4000; ++n) {
      const Point x = lattice.to_world({u(rng), u(rng), u(rng)});
      std::array<double, 9> j;
      single->apply_with_jacobian(x, j);
      min_single = std::min(min_single, det3(j));
      chain->apply_with_jacobian(x, j);
      min_chain = std::min(min_chain, det3(j));
    }
  }
  CHECK(min_single > 0);
  CHECK(min_chain > 0);
  // Well past the bound the same test does find folds, so it can fail.
  const auto wild = Transform().prepend(TransformElement::ffd(random_ffd(lattice, 1.5, 7)));
  double min_wild = 1e9;
  for (double i = 1; i < 6; i += 0.25)
    for (double j = 1; j < 6; j += 0.25)
      for (double k = 1; k < 6; k += 0.25) {
        std::array<double, 9> jac;
        wild->apply_with_jacobian(lattice.to_world({i, j, k}), jac);
        min_wild = std::min(min_wild, det3(jac));
      }
  CHECK(min_wild < 0);
}

TEST_CASE("a prepended element meets the fixed-space point first, an appended one last") {
  const auto shift = Transform::affine({1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const TransformElement scale = TransformElement::affine({2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1});
  const Point x{1, 1, 1};
  check_close(shift->prepend(scale)->apply(x), {12, 2, 2}, 1e-12);  // scale, then shift
  check_close(shift->append(scale)->apply(x), {22, 2, 2}, 1e-12);   // shift, then scale
}

TEST_CASE("a two-level FFD composition equals applying the levels one after the other") {
  const Grid coarse = oblique_grid({6, 6, 6}, {20, 20, 20}), fine = oblique_grid({11, 11, 11}, {10, 10, 10});
  const auto level1 = random_ffd(coarse, 0.4, 21), level2 = random_ffd(fine, 0.4, 22);
  const auto affine = Transform::affine(affine_example());
  // Registration order: the affine first, then level 1 prepended, then level 2 prepended.
  const auto total = affine->prepend(TransformElement::ffd(level1))->prepend(TransformElement::ffd(level2));
  const mf::IndexMap m1(coarse), m2(fine);
  for (const Point& x : {Point{10, 20, 30}, Point{40, 5, 12}, Point{-5, 33, 20}}) {
    Point p = x;
    auto d2 = level2->displacement(m2, p);
    for (int a = 0; a < 3; ++a) p[a] += d2[a];
    auto d1 = level1->displacement(m1, p);
    for (int a = 0; a < 3; ++a) p[a] += d1[a];
    check_close(total->apply(x), affine->apply(p), 1e-9);
  }
}

TEST_CASE("batch sampling and the dense field equal point-by-point sampling") {
  const Grid lattice = oblique_grid({6, 6, 6}, {10, 10, 10});
  const auto t = Transform::affine(affine_example())->prepend(TransformElement::ffd(random_ffd(lattice, 0.4, 9)));
  Grid g;
  g.dims = {9, 7, 5};
  g.spacing = {3, 4, 5};
  g.origin = {-10, 0, 5};
  const auto field = t->to_field(g);
  std::vector<Point> pts;
  for (std::int64_t k = 0; k < 5; ++k)
    for (std::int64_t j = 0; j < 7; ++j)
      for (std::int64_t i = 0; i < 9; ++i) pts.push_back(g.to_world({double(i), double(j), double(k)}));
  auto mapped = pts;
  t->apply_batch(mapped);
  for (std::size_t v = 0; v < pts.size(); ++v) {
    const auto y = t->apply(pts[v]);
    check_close(mapped[v], y, 1e-12);
    for (int a = 0; a < 3; ++a) CHECK(field->data[3 * v + a] == Approx(y[a] - pts[v][a]).margin(1e-4));
  }
  // The dense field sampled back at its grid points gives the same displacements.
  const auto as_field = Transform().prepend(TransformElement::displacement(field));
  for (std::size_t v = 0; v < pts.size(); v += 7) check_close(as_field->apply(pts[v]), mapped[v], 1e-4);
}

TEST_CASE("a dense-field element's Jacobian matches central differences inside a cell") {
  auto f = std::make_shared<mf::Field>(oblique_grid({4, 4, 4}, {2, 3, 4}));
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto& v : f->data) v = u(rng);
  const auto t = Transform().prepend(TransformElement::displacement(f));
  const Point x = f->grid.to_world({1.3, 1.6, 1.2});
  std::array<double, 9> j;
  t->apply_with_jacobian(x, j);
  const double h = 1e-5;
  for (int c = 0; c < 3; ++c) {
    Point xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    const auto yp = t->apply(xp), ym = t->apply(xm);
    for (int r = 0; r < 3; ++r) CHECK(j[3 * r + c] == Approx((yp[r] - ym[r]) / (2 * h)).margin(1e-5));
  }
}

TEST_CASE("a dense-field element's Jacobian on its own last slices is the field's, not the fade beyond them") {
  // A linear field sampled on the grid: trilinear interpolation reproduces it, so its Jacobian is I + G
  // at every voxel, the last ones included (a registration level checks its incoming transform for folds
  // at control points on the image's faces).
  auto f = std::make_shared<mf::Field>(oblique_grid({5, 4, 6}, {2, 3, 4}));
  const double g[9] = {0.05, -0.02, 0.01, 0.03, 0.04, -0.01, 0.0, 0.02, -0.03};
  for (std::int64_t v = 0; v < f->grid.voxel_count(); ++v) {
    const auto x = f->grid.to_world({double(v % 5), double((v / 5) % 4), double(v / 20)});
    for (int r = 0; r < 3; ++r) f->data[3 * v + r] = static_cast<float>(g[3 * r] * x[0] + g[3 * r + 1] * x[1] + g[3 * r + 2] * x[2]);
  }
  const auto t = Transform().prepend(TransformElement::displacement(f));
  std::array<double, 9> j;
  for (const Point at : {Point{4, 3, 5}, Point{4, 1.5, 2.5}, Point{0, 3, 0}, Point{2.5, 1.5, 5}}) {
    t->apply_with_jacobian(f->grid.to_world(at), j);
    for (int k = 0; k < 9; ++k) CHECK(j[k] == Approx((k % 4 == 0 ? 1.0 : 0.0) + g[k]).margin(1e-5));
  }
}

TEST_CASE("a dense-field element gives the same bits with or without its Jacobian, inside, at the edge and beyond") {
  auto f = std::make_shared<mf::Field>(oblique_grid({5, 4, 6}, {2, 3, 4}));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto& v : f->data) v = u(rng);
  const auto t = Transform().prepend(TransformElement::displacement(f));
  std::uniform_real_distribution<double> idx(-1.5, 6.5);
  std::array<double, 9> j;
  for (int n = 0; n < 2000; ++n) {
    const Point at{idx(rng), idx(rng), idx(rng)};
    const Point x = f->grid.to_world(n < 3 ? Point{4.0 * n / 2, 3.0, 5.0} : at);  // the last voxel exactly, too
    const auto plain = t->apply(x), with = t->apply_with_jacobian(x, j);
    for (int r = 0; r < 3; ++r) CHECK(plain[r] == with[r]);
    const auto direct = mf::sample_displacement(*f, x);
    for (int r = 0; r < 3; ++r) CHECK(direct[r] == Approx(plain[r] - x[r]).margin(1e-12));  // x + u - x: rounded
  }
}

TEST_CASE("digests are stable, and change with any coefficient, matrix entry or element order") {
  const Grid lattice = oblique_grid({5, 5, 5}, {10, 10, 10});
  const auto b = random_ffd(lattice, 0.3, 1);
  const auto t1 = Transform::affine(affine_example())->prepend(TransformElement::ffd(b));
  const auto t2 = Transform::affine(affine_example())->prepend(TransformElement::ffd(random_ffd(lattice, 0.3, 1)));
  CHECK(t1->digest() == t2->digest());
  auto b2 = std::make_shared<BSplineField>(*b);
  b2->coefficients[17] += 1e-6;
  CHECK(Transform::affine(affine_example())->prepend(TransformElement::ffd(b2))->digest() != t1->digest());
  CHECK(Transform::affine(affine_example())->append(TransformElement::ffd(b))->digest() != t1->digest());
  // The domain (the fixed grid it was estimated on) is part of the value, and kept by prepend and append.
  auto with_domain = std::make_shared<Transform>(*t1);
  with_domain->domain = oblique_grid({8, 8, 8}, {2, 2, 2});
  CHECK(with_domain->digest() != t1->digest());
  for (const auto& kept : {with_domain->prepend(TransformElement::ffd(b)), with_domain->append(TransformElement::ffd(b))}) {
    REQUIRE(kept->domain);
    CHECK(kept->domain->same_geometry(*with_domain->domain, 0));
  }
}

TEST_CASE("encode then decode gives the same transform, element by element") {
  const Grid lattice = oblique_grid({5, 4, 3}, {10, 11, 12});
  auto f = std::make_shared<mf::Field>(oblique_grid({3, 3, 3}, {5, 5, 5}));
  for (std::size_t i = 0; i < f->data.size(); ++i) f->data[i] = 0.01f * static_cast<float>(i);
  const auto t = Transform::affine(affine_example())
                     ->prepend(TransformElement::ffd(random_ffd(lattice, 0.4, 2)))
                     ->append(TransformElement::displacement(f));
  t->domain = oblique_grid({7, 6, 5}, {1.5, 1.5, 2});
  const auto back = round_trip(*t);
  REQUIRE(back->elements.size() == 3);
  REQUIRE(back->domain);
  CHECK(back->domain->same_geometry(*t->domain, 0));
  CHECK(back->digest() == t->digest());
  CHECK(back->elements[0].kind == TransformElement::Kind::BSpline);
  CHECK(back->elements[0].bspline->coefficients == t->elements[0].bspline->coefficients);
  check_close(back->apply({3, 4, 5}), t->apply({3, 4, 5}), 0);
  CHECK(t->summary() == "transform of 3 elements [ffd 5x4x3 @ 10x11x12 mm] [affine] [field]");
}

TEST_CASE("decode refuses an unknown element kind") {
  mf::ByteWriter w;
  w.put<std::uint64_t>(1);
  w.put<std::uint8_t>(7);
  mf::ByteReader r(w.buffer());
  CHECK_THROWS_WITH(Transform::decode(r), "encoded transform element 0 has unknown kind 7");
}

TEST_CASE("the covering lattice spans the image with one control point beyond each face") {
  Grid image;
  image.dims = {101, 81, 1};
  image.spacing = {1, 1.5, 2};
  image.origin = {5, 6, 7};
  const Grid l = mf::covering_lattice(image, 30);
  CHECK(l.dims == std::array<std::int64_t, 3>{7, 7, 1});  // 100 mm and 120 mm: 4 intervals each, + 3
  CHECK(l.spacing[0] == Approx(25));
  CHECK(l.spacing[1] == Approx(30));
  const auto first = l.to_world({1, 1, 0});
  check_close(first, image.origin, 1e-9);
  check_close(l.to_world({5, 5, 0}), image.to_world({100, 80, 0}), 1e-9);
}
