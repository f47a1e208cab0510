#include "nodes/image/isosurface.h"

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <sstream>

#include "nodes/image/gaussian.h"
#include "nodes/types/surface_measures.h"

namespace mf::nodes::image {

namespace {

// The value of the padding layer: far below any threshold, so flying edges puts the closing cap at the
// border voxel centres (its interpolation weight toward the pad is ~1e-30).
constexpr float kPad = -1e30f;

double determinant(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// The volume as vtkImageData in index space (spacing 1, origin 0, or -1 with the padding layer).
vtkSmartPointer<vtkImageData> index_space_volume(const Image& image, bool pad) {
  const auto& d = image.grid.dims;
  const int p = pad ? 1 : 0;
  const std::int64_t nx = d[0] + 2 * p, ny = d[1] + 2 * p, nz = d[2] + 2 * p;
  auto volume = vtkSmartPointer<vtkImageData>::New();
  volume->SetDimensions(static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz));
  volume->SetOrigin(-p, -p, -p);
  volume->SetSpacing(1, 1, 1);
  auto scalars = vtkSmartPointer<vtkFloatArray>::New();
  scalars->SetNumberOfTuples(nx * ny * nz);
  float* out = scalars->GetPointer(0);
  if (pad) std::fill(out, out + nx * ny * nz, kPad);
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      std::copy_n(image.data.data() + image.grid.index(0, j, k), d[0], out + p + nx * ((j + p) + ny * (k + p)));
  volume->GetPointData()->SetScalars(scalars);
  return volume;
}

std::string range_of(const Image& image) {
  const auto [lo, hi] = std::minmax_element(image.data.begin(), image.data.end());
  std::ostringstream s;
  s << *lo << " .. " << *hi;
  return s.str();
}

}  // namespace

IsosurfaceOut isosurface_run(const IsosurfaceIn& in, const IsosurfaceParams& p, const Context& ctx) {
  const Image* source = in.image.get();
  Image smoothed;
  if (p.sigma_mm > 0) {
    smoothed = gaussian_blur(*in.image, p.sigma_mm);
    source = &smoothed;
  }
  auto contour = vtkSmartPointer<vtkFlyingEdges3D>::New();
  contour->SetInputData(index_space_volume(*source, p.close_at_border));
  contour->SetValue(0, p.threshold);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->InterpolateAttributesOff();
  contour->Update();
  ctx.check_cancelled();
  vtkPolyData* poly = contour->GetOutput();
  if (!poly || poly->GetNumberOfPolys() == 0)
    throw Error("the image does not cross threshold " + param_text(p.threshold) + " (its intensities are " +
                    range_of(*source) + ")",
                "choose a threshold between the background's and the object's intensities");

  // Index space -> world mm. Flying edges orients triangles outwards (their right-hand normals point
  // towards values below the threshold) in index space; a mirroring direction matrix reverses that.
  Surface all;
  const vtkIdType n_points = poly->GetNumberOfPoints();
  all.points.resize(static_cast<std::size_t>(n_points));
  double x[3];
  for (vtkIdType i = 0; i < n_points; ++i) {
    poly->GetPoint(i, x);
    all.points[i] = source->grid.to_world({x[0], x[1], x[2]});
  }
  const bool flip = determinant(in.image->grid.direction) < 0;
  all.triangles.reserve(static_cast<std::size_t>(poly->GetNumberOfPolys()));
  auto cells = vtk::TakeSmartPointer(poly->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell()) {
    vtkIdType count;
    const vtkIdType* ids;
    cells->GetCurrentCell(count, ids);
    if (count != 3) continue;  // flying edges emits triangles only
    all.triangles.push_back(flip ? std::array<std::int64_t, 3>{ids[0], ids[2], ids[1]}
                                 : std::array<std::int64_t, 3>{ids[0], ids[1], ids[2]});
  }

  std::int32_t n_components = 0;
  const auto component = triangle_components(all, n_components);
  std::vector<std::int64_t> size(static_cast<std::size_t>(n_components), 0);
  for (const auto c : component) ++size[c];
  auto surface = std::make_shared<Surface>();
  if (p.components == "largest" && n_components > 1) {
    const auto largest = static_cast<std::int32_t>(std::max_element(size.begin(), size.end()) - size.begin());
    std::vector<std::int64_t> keep;
    keep.reserve(static_cast<std::size_t>(size[largest]));
    for (std::size_t t = 0; t < component.size(); ++t)
      if (component[t] == largest) keep.push_back(static_cast<std::int64_t>(t));
    *surface = keep_triangles(all, keep);
  } else {
    *surface = std::move(all);
  }

  auto stats = std::make_shared<Scalars>();
  stats->set("triangles", static_cast<double>(surface->triangles.size()))
      .set("points", static_cast<double>(surface->points.size()))
      .set("components", static_cast<double>(n_components))
      .set("open_edges", static_cast<double>(open_edges(*surface)))
      .set("area", surface_area(*surface), "mm^2")
      .set("volume", enclosed_volume(*surface), "mm^3");
  return {surface, stats};
}

NodeType isosurface_node() {
  return NodeSpec<IsosurfaceIn, IsosurfaceOut, IsosurfaceParams>("image.isosurface", 1)
      .doc("The surface where the image crosses a threshold (VTK flying edges), in world mm, triangles oriented "
           "outwards (towards values below the threshold); by default its largest connected part, closed at the "
           "image border (thesis section 5.2.1: skin and bone surfaces of the atlas image).")
      .input("image", &IsosurfaceIn::image, "image to contour (e.g. a head MR or CT, or a mask at 0.5)")
      .output("surface", &IsosurfaceOut::surface, "triangle surface, world mm (RAS)")
      .output("stats", &IsosurfaceOut::stats,
              "triangles, points, components (before keeping the largest), open_edges (0 = closed), area "
              "(mm^2), volume (mm^3 enclosed, positive when outward)")
      .param("threshold", &IsosurfaceParams::threshold, "intensity", any_value(),
             "iso-value; voxels above it are inside (for integer images prefer a value between two integers)")
      .param("sigma_mm", &IsosurfaceParams::sigma_mm, "mm", at_least(0.0), "Gaussian pre-smoothing sd; 0 = none")
      .choice("components", &IsosurfaceParams::components, {"largest", "all"},
              "largest: only the connected part with the most triangles (drops noise islands and inner cavities)")
      .param("close_at_border", &IsosurfaceParams::close_at_border, "", any_value(),
             "contour with one voxel of background around the image, so an object cut by the border is closed "
             "there (at the border voxel centres)")
      .run(&isosurface_run);
}

}  // namespace mf::nodes::image
