#include "nodes/mesh/voxelize.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nodes/mesh/boundary.h"
#include "nodes/mesh/scanline.h"
#include "nodes/types/surface_measures.h"

namespace mf::nodes::mesh {

namespace {

// Beyond this the image is surely a units mistake (a mesh in metres voxelised at 1 mm is not, one in
// micrometres is): 2^31 voxels, 8 GB of float32.
constexpr double kMaxVoxels = 2147483648.0;

std::vector<float> gaussian_weights(double sigma) {
  const int radius = static_cast<int>(std::ceil(3 * sigma));
  std::vector<float> w(2 * radius + 1);
  double sum = 0;
  for (int t = -radius; t <= radius; ++t) sum += std::exp(-0.5 * t * t / (sigma * sigma));
  for (int t = -radius; t <= radius; ++t) w[t + radius] = static_cast<float>(std::exp(-0.5 * t * t / (sigma * sigma)) / sum);
  return w;
}

// One axis of the separable blur, `src` -> `dst`. The volume is seen as [outer][n][inner] with the axis
// in the middle; for y and z whole rows of `inner` voxels are weighted and added (contiguous, vectorised).
void blur_axis(const float* src, float* dst, const Grid& grid, int axis, const std::vector<float>& w) {
  const auto& d = grid.dims;
  const std::int64_t n = d[axis];
  const std::int64_t inner = axis == 0 ? 1 : axis == 1 ? d[0] : d[0] * d[1];
  const std::int64_t outer = axis == 0 ? d[1] * d[2] : axis == 1 ? d[2] : 1;
  const auto radius = static_cast<std::int64_t>(w.size() / 2);
  if (axis == 0) {
    parallel_for(0, outer, 64, [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t line = lo; line < hi; ++line) {
        const float* s = src + line * n;
        float* o = dst + line * n;
        for (std::int64_t i = 0; i < n; ++i) {
          float acc = 0;
          for (std::int64_t t = -radius; t <= radius; ++t) acc += w[t + radius] * s[std::clamp<std::int64_t>(i + t, 0, n - 1)];
          o[i] = acc;
        }
      }
    });
    return;
  }
  parallel_for(0, outer * n, 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t r = lo; r < hi; ++r) {
      const std::int64_t o = r / n, m = r % n;
      float* out = dst + r * inner;
      std::fill(out, out + inner, 0.0f);
      for (std::int64_t t = -radius; t <= radius; ++t) {
        const float* s = src + (o * n + std::clamp<std::int64_t>(m + t, 0, n - 1)) * inner;
        const float wt = w[t + radius];
        for (std::int64_t x = 0; x < inner; ++x) out[x] += wt * s[x];
      }
    }
  });
}

}  // namespace

Grid bounding_grid(const std::vector<std::array<double, 3>>& points, double spacing_mm, double margin_mm) {
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto& x : points)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
  Grid g;
  double voxels = 1;
  for (int a = 0; a < 3; ++a) {
    const double extent = hi[a] - lo[a] + 2 * margin_mm;
    const double n = std::ceil(extent / spacing_mm) + 1;
    voxels *= n;
    if (!(voxels <= kMaxVoxels))
      throw Error("the voxelised image would have over 2^31 voxels (the surface spans " +
                      std::to_string(hi[a] - lo[a]) + " mm on axis " + std::to_string(a) + " at " +
                      std::to_string(spacing_mm) + " mm voxels)",
                  "raise spacing_mm, or check the units: surfaces are in mm inside graphs");
    g.dims[a] = static_cast<std::int64_t>(n);
    g.spacing[a] = spacing_mm;
    g.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * spacing_mm * (n - 1);
  }
  return g;
}

void blur_voxels(std::vector<float>& data, const Grid& grid, double sigma_vox) {
  if (sigma_vox <= 0) return;
  const auto w = gaussian_weights(sigma_vox);
  std::vector<float> tmp(data.size());
  for (int axis = 0; axis < 3; ++axis) {
    if (grid.dims[axis] < 2) continue;
    blur_axis(data.data(), tmp.data(), grid, axis, w);
    data.swap(tmp);
  }
}

VoxelizeOut voxelize_run(const VoxelizeIn& in, const VoxelizeParams& p, const Context& ctx) {
  if (static_cast<bool>(in.surface) == static_cast<bool>(in.mesh))
    throw Error(in.surface ? "both a surface and a mesh are connected" : "neither a surface nor a mesh is connected",
                "connect exactly one: surface (a closed triangle surface) or mesh (its boundary is voxelised)");
  Surface from_mesh;
  if (in.mesh) {
    from_mesh = boundary_surface(*in.mesh).surface;
    if (from_mesh.triangles.empty())
      throw Error("the mesh has no boundary faces to voxelise", "give a volume mesh or a closed surface mesh");
  }
  const Surface& surface = in.surface ? *in.surface : from_mesh;
  if (surface.triangles.empty())
    throw Error("the surface has no triangles", "give a closed surface, e.g. an image.isosurface output");
  const std::int64_t open = open_edges(surface);
  if (open > 0)
    ctx.log("warning: mesh.voxelize: the surface has " + std::to_string(open) +
            " edges not shared by exactly two triangles: it is not closed, so inside is ill-defined near its holes");

  const Grid grid = in.reference ? in.reference->grid : bounding_grid(surface.points, p.spacing_mm, p.margin_mm);
  auto image = std::make_shared<Image>();
  image->grid = grid;
  image->data = inside_mask(surface, grid, p.inside == "nonzero" ? InsideRule::NonZero : InsideRule::Parity);
  ctx.check_cancelled();
  std::int64_t inside = 0;
  for (const float v : image->data) inside += v > 0;
  blur_voxels(image->data, grid, p.sigma_vox);  // thesis 6.2.2.1: Gaussian filter for anti-aliasing

  const double voxel_mm3 = grid.spacing[0] * grid.spacing[1] * grid.spacing[2];
  auto stats = std::make_shared<Scalars>();
  stats->set("voxels_inside", static_cast<double>(inside))
      .set("volume", static_cast<double>(inside) * voxel_mm3, "mm^3")
      .set("surface_volume", std::abs(enclosed_volume(surface)), "mm^3")
      .set("open_edges", static_cast<double>(open));
  return {image, stats};
}

NodeType voxelize_node() {
  return NodeSpec<VoxelizeIn, VoxelizeOut, VoxelizeParams>("mesh.voxelize", 1)
      .doc("A closed surface, or the boundary of a volume mesh, to a synthetic image: 1 at voxel centres inside, 0 "
           "outside, then a Gaussian blur for anti-aliasing (thesis section 6.2.2.1, level 1).")
      .optional_input("surface", &VoxelizeIn::surface, "closed triangle surface, world mm (give this or mesh)")
      .optional_input("mesh", &VoxelizeIn::mesh, "volume mesh whose boundary is voxelised, world mm (or surface)")
      .optional_input("reference", &VoxelizeIn::reference,
                      "image whose grid the result takes (else a RAS grid of spacing_mm around the surface)")
      .output("image", &VoxelizeOut::image, "float32 image: 1 inside, 0 outside, blurred by sigma_vox")
      .output("stats", &VoxelizeOut::stats,
              "voxels_inside, volume (mm^3, voxels inside x voxel volume), surface_volume (mm^3, enclosed by the "
              "surface), open_edges")
      .param("spacing_mm", &VoxelizeParams::spacing_mm, "mm", at_least(0.01), "voxel size without a reference")
      .param("margin_mm", &VoxelizeParams::margin_mm, "mm", at_least(0.0),
             "background beyond the surface's bounding box without a reference")
      .param("sigma_vox", &VoxelizeParams::sigma_vox, "vox", at_least(0.0),
             "anti-aliasing Gaussian sd in voxels (0.65: MATLAB smooth3's 3x3x3 default); 0 = binary")
      .choice("inside", &VoxelizeParams::inside, {"parity", "nonzero"},
              "parity: odd crossing count (any orientation); nonzero: winding number, unions overlapping parts")
      .run(&voxelize_run);
}

}  // namespace mf::nodes::mesh
