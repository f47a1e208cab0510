#include "nodes/image/pad_common.h"

#include <algorithm>
#include <cmath>

#include "nodes/image/interpolate.h"

namespace mf::nodes::image {

Grid common_grid(const Grid& a, const Grid& b, double margin_mm) {
  std::array<double, 3> lo{0, 0, 0}, hi;
  for (int ax = 0; ax < 3; ++ax) hi[ax] = static_cast<double>(a.dims[ax] - 1);
  for (int c = 0; c < 8; ++c) {
    const std::array<double, 3> corner{(c & 1) ? double(b.dims[0] - 1) : 0.0, (c & 2) ? double(b.dims[1] - 1) : 0.0,
                                       (c & 4) ? double(b.dims[2] - 1) : 0.0};
    const auto ijk = a.to_index(b.to_world(corner));
    for (int ax = 0; ax < 3; ++ax) lo[ax] = std::min(lo[ax], ijk[ax]), hi[ax] = std::max(hi[ax], ijk[ax]);
  }
  Grid g = a;
  std::array<double, 3> first;
  for (int ax = 0; ax < 3; ++ax) {
    if (a.dims[ax] == 1 && b.dims[ax] == 1) {
      first[ax] = 0;
      continue;
    }
    const double m = margin_mm / a.spacing[ax];
    first[ax] = std::floor(lo[ax] - m + 1e-6);
    g.dims[ax] = static_cast<std::int64_t>(std::ceil(hi[ax] + m - 1e-6) - first[ax]) + 1;
  }
  g.origin = a.to_world(first);
  return g;
}

PadCommonOut pad_common_run(const PadCommonIn& in, const PadCommonParams& p, const Context&) {
  const Grid g = common_grid(in.a->grid, in.b->grid, p.margin_mm);
  const float pad = static_cast<float>(p.pad_value);
  // a sits on the common lattice: copy it at its integer offset, no interpolation.
  auto a = std::make_shared<Image>(g);
  std::fill(a->data.begin(), a->data.end(), pad);
  const auto off = g.to_index(in.a->grid.origin);
  const std::int64_t oi = std::llround(off[0]), oj = std::llround(off[1]), ok = std::llround(off[2]);
  const Grid& ag = in.a->grid;
  for (std::int64_t k = 0; k < ag.dims[2]; ++k)
    for (std::int64_t j = 0; j < ag.dims[1]; ++j)
      std::copy_n(&in.a->data[ag.index(0, j, k)], ag.dims[0], &a->data[g.index(oi, oj + j, ok + k)]);
  auto b = std::make_shared<Image>(warp_image(*in.b, g, Transform(), Interpolation::Linear, pad));
  return {a, b};
}

NodeType pad_common_node() {
  return NodeSpec<PadCommonIn, PadCommonOut, PadCommonParams>("image.pad_common", 1)
      .doc("Puts two images on one grid: a's voxel lattice grown to hold b's extent (plus a margin); a is "
           "copied, b resampled (linear).")
      .input("a", &PadCommonIn::a, "image whose spacing and orientation the common grid keeps (the fixed image)")
      .input("b", &PadCommonIn::b, "the other image")
      .output("a", &PadCommonOut::a, "a on the common grid")
      .output("b", &PadCommonOut::b, "b on the common grid")
      .param("margin_mm", &PadCommonParams::margin_mm, "mm", in_range(0.0, 1000.0), "extra border on every side")
      .param("pad_value", &PadCommonParams::pad_value, "intensity", any_value(), "value of the added voxels")
      .run(&pad_common_run);
}

}  // namespace mf::nodes::image
