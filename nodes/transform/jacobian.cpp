#include "nodes/transform/jacobian.h"

#include <algorithm>
#include <limits>

#include "nodes/types/field_jacobian.h"
#include "nodes/types/sampling.h"

namespace mf::nodes::transform {

namespace {

double det3(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// det(dT/dx) exactly at every voxel of g.
std::shared_ptr<Image> determinants(const Transform& t, const Grid& g) {
  auto det = std::make_shared<Image>(g);
  const TransformSampler chain(t);
  const std::int64_t nx = g.dims[0], ny = g.dims[1];
  parallel_for(0, g.dims[1] * g.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    std::array<double, 9> jac;
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      for (std::int64_t i = 0; i < nx; ++i) {
        chain.apply_with_jacobian(g.to_world({static_cast<double>(i), j, k}), jac);
        det->data[static_cast<std::size_t>(i + nx * row)] = static_cast<float>(det3(jac));
      }
    }
  });
  return det;
}

}  // namespace

JacobianOut jacobian_run(const JacobianIn& in, const JacobianParams& p, const Context&) {
  const Grid& g = in.reference->grid;
  if (in.mask && !in.mask->grid.same_geometry(g, 1e-4))
    throw Error("mask (" + in.mask->grid.describe() + ") is not on the reference grid (" + g.describe() + ")",
                "resample the mask onto the reference image's grid");
  const Grid coarse = sampling_grid(g, p.sample_spacing_mm);
  std::shared_ptr<Image> det;
  const auto& el = in.transform->elements;
  if (el.size() == 1 && el[0].kind == TransformElement::Kind::Displacement && el[0].field->grid.same_geometry(g, 1e-4)) {
    // A field sampled on the reference grid (transform.from_field's): measured at its own samples.
    det = std::make_shared<Image>();
    det->grid = g;
    det->data = field_determinants(*el[0].field);
  } else if (p.sample_spacing_mm <= 0 || coarse.voxel_count() == g.voxel_count()) {
    det = determinants(*in.transform, g);
  } else {
    det = std::make_shared<Image>();  // not Image(g): its zeroed data would be replaced at once
    det->grid = g;
    det->data = upsample(coarse, determinants(*in.transform, coarse)->data, 1, g);
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  std::int64_t n = 0, folded = 0;
  for (std::size_t v = 0; v < det->data.size(); ++v) {
    if (in.mask && in.mask->data[v] <= 0.5f) continue;
    const double d = det->data[v];
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    sum += d;
    folded += d <= 0;
    ++n;
  }
  if (n == 0) throw Error("the mask selects no voxel", "a mask voxel counts when its value is above 0.5");
  auto stats = std::make_shared<Scalars>();
  stats->set("min_det", lo).set("max_det", hi).set("mean_det", sum / static_cast<double>(n))
      .set("folded_voxels", static_cast<double>(folded))
      .set("fold_fraction", static_cast<double>(folded) / static_cast<double>(n));
  return {det, stats};
}

NodeType jacobian_node() {
  return NodeSpec<JacobianIn, JacobianOut, JacobianParams>("transform.jacobian", 6)
      .doc("The Jacobian determinant of the transform at every voxel of the reference grid, exact through "
           "the whole chain; a determinant <= 0 is a fold. A dense field on the reference grid itself (e.g. "
           "transform.from_field's) is measured by central differences at its samples, where its trilinear "
           "interpolant has kinks, as elastix's spatialJacobian measures a field.")
      .input("transform", &JacobianIn::transform, "transform to measure")
      .input("reference", &JacobianIn::reference, "image whose grid the determinant is sampled on")
      .optional_input("mask", &JacobianIn::mask, "restrict the statistics to voxels above 0.5")
      .output("determinant", &JacobianOut::determinant, "det(dT/dx) per voxel (1 = volume kept)")
      .output("stats", &JacobianOut::stats, "min_det, max_det, mean_det, folded_voxels, fold_fraction")
      .param("sample_spacing_mm", &JacobianParams::sample_spacing_mm, "mm", in_range(0.0, 100.0),
             "0: exact at every voxel; else exact on a grid this coarse over the same extent, trilinear between "
             "(so min_det is the smallest sampled value)")
      .run(&jacobian_run);
}

}  // namespace mf::nodes::transform
