#include <catch2/catch.hpp>

#include <cmath>

#include "nodes/transform/compose.h"
#include "nodes/transform/from_field.h"
#include "nodes/transform/jacobian.h"
#include "nodes/types/sampling.h"
#include "nodes/transform/to_field.h"

using namespace mf;
using namespace mf::nodes::transform;

namespace {

std::shared_ptr<Image> reference_image() {
  Grid g;
  g.dims = {10, 9, 8};
  g.spacing = {2, 2, 2};
  g.origin = {-9, -8, -7};
  return std::make_shared<Image>(g);
}

std::shared_ptr<Transform> ffd_transform(double amplitude) {
  Grid lattice;
  lattice.dims = {5, 5, 5};
  lattice.spacing = {6, 6, 6};
  lattice.origin = {-15, -14, -13};
  auto b = std::make_shared<BSplineField>(lattice);
  b->coefficients[3 * lattice.index(2, 2, 2)] = amplitude;      // centre control point pushed along +x
  b->coefficients[3 * lattice.index(3, 2, 2)] = -amplitude;     // its +x neighbour pulled back
  return Transform().prepend(TransformElement::ffd(b));
}

}  // namespace

TEST_CASE("transform.to_field equals the transform sampled at each voxel centre") {
  const auto ref = reference_image();
  const auto t = ffd_transform(2.0)->append(TransformElement::affine({1, 0, 0, 3, 0, 1, 0, -1, 0, 0, 1, 0.5, 0, 0, 0, 1}));
  const auto f = to_field_run({t, ref}, {}, null_context()).field;
  REQUIRE(f->grid.same_geometry(ref->grid));
  for (std::int64_t v = 0; v < ref->grid.voxel_count(); v += 37) {
    const std::int64_t i = v % 10, j = (v / 10) % 9, k = v / 90;
    const auto x = ref->grid.to_world({double(i), double(j), double(k)});
    const auto y = t->apply(x);
    for (int a = 0; a < 3; ++a) CHECK(f->data[3 * v + a] == Approx(y[a] - x[a]).margin(1e-5));
  }
}

TEST_CASE("transform.jacobian of a uniform scaling is its volume factor everywhere") {
  const auto t = Transform::affine({2, 0, 0, 1, 0, 1.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1});
  const auto out = jacobian_run({t, reference_image(), nullptr}, {}, null_context());
  CHECK(out.stats->get("min_det").value() == Approx(1.5));
  CHECK(out.stats->get("max_det").value() == Approx(1.5));
  CHECK(out.stats->get("fold_fraction").value() == 0);
}

TEST_CASE("transform.jacobian finds the folds of an FFD pushed past its injectivity bound, and none below it") {
  const auto gentle = jacobian_run({ffd_transform(0.4 * 6), reference_image(), nullptr}, {}, null_context());
  CHECK(gentle.stats->get("min_det").value() > 0);
  CHECK(gentle.stats->get("folded_voxels").value() == 0);
  const auto wild = jacobian_run({ffd_transform(4 * 6), reference_image(), nullptr}, {}, null_context());
  CHECK(wild.stats->get("min_det").value() < 0);
  CHECK(wild.stats->get("folded_voxels").value() > 0);
  CHECK(wild.stats->get("fold_fraction").value() < 1);
}

TEST_CASE("transform.jacobian of a dense field on the reference grid: central differences, exact for a linear field up to the faces") {
  // An affine's field sampled on an oblique grid: central and one-sided differences of a linear field are
  // exact, so every voxel, faces included, has the affine's determinant.
  const auto ref = reference_image();
  Grid g = ref->grid;
  const double c = std::cos(0.4), s = std::sin(0.4);
  g.direction = {c, 0, s, 0, 1, 0, -s, 0, c};
  auto oblique = std::make_shared<Image>(g);
  const auto affine = Transform::affine({1.2, 0.1, 0, 2, 0, 0.9, 0.05, -1, 0.02, 0, 1.1, 0.5, 0, 0, 0, 1});
  const double det = 1.2 * (0.9 * 1.1 - 0.05 * 0) - 0.1 * (0 * 1.1 - 0.05 * 0.02) + 0 * (0 * 0 - 0.9 * 0.02);
  const auto dense = from_field_run({to_field_run({affine, oblique}, {}, null_context()).field}, {}, null_context()).transform;
  const auto out = jacobian_run({dense, oblique, nullptr}, {}, null_context());
  CHECK(out.stats->get("min_det").value() == Approx(det).epsilon(1e-5));
  CHECK(out.stats->get("max_det").value() == Approx(det).epsilon(1e-5));

  // A displacement that folds the middle slab (u_x = -3 x inside |x| < 2 mm): found there only.
  auto f = std::make_shared<Field>(ref->grid);
  for (std::int64_t v = 0; v < ref->grid.voxel_count(); ++v) {
    const auto x = ref->grid.to_world({double(v % 10), double((v / 10) % 9), double(v / 90)});
    f->data[3 * v] = static_cast<float>(std::abs(x[0]) < 2 ? -3 * x[0] : (x[0] > 0 ? -6.0 : 6.0));
  }
  const auto folded = jacobian_run({Transform().prepend(TransformElement::displacement(f)), ref, nullptr}, {}, null_context());
  CHECK(folded.stats->get("min_det").value() < 0);
  CHECK(folded.stats->get("folded_voxels").value() == 2 * 9 * 8);  // the slabs x = -1 and x = 1 mm
}

TEST_CASE("transform.compose applies first, then second") {
  const auto shift = Transform::affine({1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const auto scale = Transform::affine({2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1});
  const auto t = compose_run({shift, scale}, {}, null_context()).transform;
  const auto y = t->apply({1, 1, 1});
  CHECK(y[0] == Approx(22));
  CHECK(y[1] == Approx(2));
}

TEST_CASE("transform.from_field warps onto the field's grid exactly as the transform the field came from") {
  const auto ref = reference_image();
  for (std::int64_t v = 0; v < ref->grid.voxel_count(); ++v) ref->data[v] = static_cast<float>((v * 7919) % 101);
  const auto t = ffd_transform(2.0)->append(TransformElement::affine({1, 0, 0, 0.7, 0, 1, 0, -0.4, 0, 0, 1, 0.3, 0, 0, 0, 1}));
  const auto field = to_field_run({t, ref}, {}, null_context()).field;
  const auto as_transform = from_field_run({field}, {}, null_context()).transform;
  REQUIRE(as_transform->elements.size() == 1);
  REQUIRE(as_transform->domain);
  CHECK(as_transform->domain->same_geometry(ref->grid));
  // At every voxel of the field's grid the dense transform gives the chain's point (float32 rounding).
  for (std::int64_t v = 0; v < ref->grid.voxel_count(); ++v) {
    const auto x = ref->grid.to_world({double(v % 10), double((v / 10) % 9), double(v / 90)});
    const auto a = t->apply(x), b = as_transform->apply(x);
    for (int c = 0; c < 3; ++c) CHECK(b[c] == Approx(a[c]).margin(1e-5));
  }
  // Between voxels it is the trilinear interpolant, not the chain: a mid-cell point differs.
  const auto mid = ref->grid.to_world({3.5, 3.5, 3.5});  // beside the pushed control point
  const auto a = t->apply(mid), b = as_transform->apply(mid);
  CHECK(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 1e-4);
}

TEST_CASE("sampled on a coarser grid, the field and the determinant interpolate the exact ones closely") {
  Grid g;
  g.dims = {41, 37, 30};
  g.spacing = {0.8, 0.8, 1.0};
  g.origin = {-15, -14, -13};
  const auto ref = std::make_shared<Image>(g);
  const auto t = ffd_transform(1.5);  // 6 mm control spacing
  const Grid coarse = sampling_grid(g, 2.0);
  // The coarse grid spans the reference exactly: same first and last voxel centres.
  const auto last = g.to_world({40, 36, 29}), coarse_last = coarse.to_world({double(coarse.dims[0] - 1), double(coarse.dims[1] - 1),
                                                                             double(coarse.dims[2] - 1)});
  for (int a = 0; a < 3; ++a) CHECK(coarse_last[a] == Approx(last[a]).margin(1e-9));
  CHECK(coarse.spacing[0] <= 2.0);
  CHECK(coarse.voxel_count() < g.voxel_count() / 8);

  ToFieldParams fp;
  const auto exact = to_field_run({t, ref}, fp, null_context()).field;
  fp.sample_spacing_mm = 2.0;
  const auto sampled = to_field_run({t, ref}, fp, null_context()).field;
  double worst = 0;
  for (std::size_t i = 0; i < exact->data.size(); ++i) worst = std::max(worst, double(std::abs(exact->data[i] - sampled->data[i])));
  CHECK(worst > 0);     // it did interpolate
  CHECK(worst < 0.05);  // mm, for displacements up to ~0.5 mm varying over 6 mm

  JacobianParams jp;
  const auto det_exact = jacobian_run({t, ref, nullptr}, jp, null_context());
  jp.sample_spacing_mm = 2.0;
  const auto det_sampled = jacobian_run({t, ref, nullptr}, jp, null_context());
  CHECK(det_sampled.stats->get("min_det").value() == Approx(det_exact.stats->get("min_det").value()).margin(0.02));
  for (std::size_t i = 0; i < det_exact.determinant->data.size(); i += 7)
    CHECK(det_sampled.determinant->data[i] == Approx(det_exact.determinant->data[i]).margin(0.03));
}

TEST_CASE("sampled on a coarser grid, a linear field is reproduced at every voxel, borders included") {
  // Cubic interpolation continued linearly beyond the coarse grid's ends reproduces an affine's field
  // exactly (float rounding), where a clamped or zero continuation would bend it at the faces.
  Grid g;
  g.dims = {23, 17, 2};  // an axis of two voxels: one coarse interval, both ends at once
  g.spacing = {0.7, 0.9, 1.5};
  g.origin = {-8, -7, -1};
  const auto ref = std::make_shared<Image>(g);
  const auto t = Transform::affine({1.1, 0.05, 0.02, 2, -0.03, 0.95, 0.04, -1, 0.01, 0.02, 1.05, 0.5, 0, 0, 0, 1});
  ToFieldParams fp;
  const auto exact = to_field_run({t, ref}, fp, null_context()).field;
  fp.sample_spacing_mm = 3.0;
  const auto sampled = to_field_run({t, ref}, fp, null_context()).field;
  REQUIRE(sampling_grid(g, 3.0).voxel_count() < g.voxel_count() / 4);
  for (std::size_t i = 0; i < exact->data.size(); ++i) CHECK(sampled->data[i] == Approx(exact->data[i]).margin(2e-5));
}
