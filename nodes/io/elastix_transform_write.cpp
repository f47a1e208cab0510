#include "nodes/io/elastix_transform.h"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <functional>

#include "framework/error.h"
#include "framework/registry.h"
#include "nodes/io/elastix_parameters.h"
#include "nodes/io/metaimage.h"

// Writing: the reading side and what elastix means are in elastix_transform.cpp and the header.
namespace mf::nodes::io {

namespace {

namespace fs = std::filesystem;

constexpr double kFlip[3] = {-1, -1, 1};  // LPS <-> RAS

bool planar_grid(const Grid& g) {
  const auto& d = g.direction;
  return g.dims[2] == 1 && d[2] == 0 && d[5] == 0 && d[6] == 0 && d[7] == 0 && d[8] == 1;
}

bool planar(const TransformElement& e) {
  if (e.kind == TransformElement::Kind::Affine) {
    const auto& m = e.matrix;
    return m[2] == 0 && m[6] == 0 && m[8] == 0 && m[9] == 0 && m[10] == 1 && m[11] == 0;
  }
  if (e.kind != TransformElement::Kind::BSpline || !planar_grid(e.bspline->lattice)) return false;
  const auto& c = e.bspline->coefficients;
  for (std::size_t v = 2; v < c.size(); v += 3)
    if (c[v] != 0) return false;
  return true;
}

// A grid's geometry as elastix writes it, LPS, `d` axes: "<prefix>Size", "<prefix>Index", ... lines.
std::string geometry_lines(const Grid& g, int d, const std::string& prefix) {
  std::vector<double> size, index, spacing, origin, direction;
  for (int c = 0; c < d; ++c) {
    size.push_back(static_cast<double>(g.dims[c]));
    index.push_back(0);
    spacing.push_back(g.spacing[c]);
    origin.push_back(kFlip[c] * g.origin[c]);
    for (int r = 0; r < d; ++r) direction.push_back(kFlip[r] * g.direction[3 * r + c]);
  }
  return elastix_numbers_line(prefix + "Size", size) + elastix_numbers_line(prefix + "Index", index) +
         elastix_numbers_line(prefix + "Spacing", spacing) + elastix_numbers_line(prefix + "Origin", origin) +
         elastix_numbers_line(prefix + "Direction", direction);
}

struct ElementFile {
  std::string text;
  std::optional<Volume> field;  // a dense field's values, LPS, for its .mha
  fs::path field_path;
};

// The lattice grown by zero control points until at least 3 zero layers lie beyond its non-zero ones on
// every side: elastix's valid region (index in [1, size-2)) then covers all of our support, so elastix
// evaluates the same function everywhere. A lattice read back keeps the padding; writing it again adds none.
BSplineField padded(const BSplineField& b, int d) {
  const Grid& g = b.lattice;
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
  const auto layer_is_zero = [&](int axis, std::int64_t at) {
    for (std::int64_t k = 0; k < g.dims[2]; ++k)
      for (std::int64_t j = 0; j < g.dims[1]; ++j)
        for (std::int64_t i = 0; i < g.dims[0]; ++i) {
          const std::int64_t idx[3] = {i, j, k};
          if (idx[axis] != at) continue;
          const double* c = &b.coefficients[3 * static_cast<std::size_t>(g.index(i, j, k))];
          if (c[0] != 0 || c[1] != 0 || c[2] != 0) return false;
        }
    return true;
  };
  for (int a = 0; a < d; ++a) {
    std::int64_t zl = 0, zh = 0;
    while (zl < g.dims[a] && zl < 3 && layer_is_zero(a, zl)) ++zl;
    while (zh < g.dims[a] && zh < 3 && layer_is_zero(a, g.dims[a] - 1 - zh)) ++zh;
    lo[a] = 3 - zl;
    hi[a] = 3 - zh;
  }
  Grid p = g;
  for (int a = 0; a < 3; ++a) p.dims[a] += lo[a] + hi[a];
  p.origin = g.to_world({-static_cast<double>(lo[0]), -static_cast<double>(lo[1]), -static_cast<double>(lo[2])});
  BSplineField out(p);
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i) {
        const double* from = &b.coefficients[3 * static_cast<std::size_t>(g.index(i, j, k))];
        double* to = &out.coefficients[3 * static_cast<std::size_t>(p.index(i + lo[0], j + lo[1], k + lo[2]))];
        std::copy(from, from + 3, to);
      }
  return out;
}

std::string affine_text(const std::array<double, 16>& m, int d) {
  std::vector<double> p;
  for (int r = 0; r < d; ++r)
    for (int c = 0; c < d; ++c) p.push_back(kFlip[r] * m[4 * r + c] * kFlip[c]);
  for (int r = 0; r < d; ++r) p.push_back(kFlip[r] * m[4 * r + 3]);
  return elastix_line("Transform", {"\"AffineTransform\""}) + elastix_numbers_line("NumberOfParameters", {double(p.size())}) +
         elastix_numbers_line("TransformParameters", p) +
         elastix_numbers_line("CenterOfRotationPoint", std::vector<double>(d, 0.0));
}

std::string bspline_text(const BSplineField& b, int d) {
  const BSplineField pb = padded(b, d);
  const Grid& g = pb.lattice;
  const std::size_t n = static_cast<std::size_t>(g.voxel_count());
  std::vector<double> p(d * n);
  for (std::size_t v = 0; v < n; ++v)
    for (int c = 0; c < d; ++c) p[c * n + v] = kFlip[c] * pb.coefficients[3 * v + c];
  for (double v : p)
    if (!std::isfinite(v))
      throw Error("cannot write the transform as elastix text: a B-spline coefficient is not a finite number",
                  "the registration that made it diverged; check its stats");
  return elastix_line("Transform", {"\"BSplineTransform\""}) + elastix_numbers_line("NumberOfParameters", {double(p.size())}) +
         elastix_numbers_line("TransformParameters", p) + geometry_lines(g, d, "Grid") +
         elastix_line("BSplineTransformSplineOrder", {"3"}) + elastix_line("UseCyclicTransform", {"\"false\""});
}

fs::path absolute_path(const fs::path& p) { return fs::absolute(p).lexically_normal(); }

}  // namespace

std::optional<Grid> elastix_reference_grid(const Transform& t) {
  Eigen::Matrix4d lead = Eigen::Matrix4d::Identity();  // the affines met before the first deformable element
  for (const auto& e : t.elements) {
    if (e.kind == TransformElement::Kind::Affine) {
      lead = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(e.matrix.data()) * lead;
      continue;
    }
    Grid region;
    if (e.kind == TransformElement::Kind::BSpline) {
      const Grid& l = e.bspline->lattice;
      region.direction = l.direction;
      std::array<double, 3> first{0, 0, 0};
      for (int a = 0; a < 3; ++a) {
        const bool interior = l.dims[a] >= 4;
        region.dims[a] = interior ? 4 * (l.dims[a] - 3) + 1 : l.dims[a];
        region.spacing[a] = interior ? l.spacing[a] / 4 : l.spacing[a];
        first[a] = interior ? 1 : 0;
      }
      region.origin = l.to_world(first);
    } else {
      region = e.field->grid;
    }
    if (lead.isIdentity(0.0)) return region;
    const Eigen::Matrix4d inv = lead.inverse();
    if (!inv.allFinite()) return std::nullopt;
    Grid back = region;
    const Eigen::Vector4d o = inv * Eigen::Vector4d(region.origin[0], region.origin[1], region.origin[2], 1);
    back.origin = {o[0], o[1], o[2]};
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d axis(region.direction[c], region.direction[3 + c], region.direction[6 + c]);
      const Eigen::Vector3d col = inv.topLeftCorner<3, 3>() * (axis * region.spacing[c]);
      back.spacing[c] = col.norm();
      for (int r = 0; r < 3; ++r) back.direction[3 * r + c] = col[r] / back.spacing[c];
    }
    return back;
  }
  return std::nullopt;
}

void write_elastix_transform(const Transform& t, const fs::path& path, const Grid* reference, const Context& ctx) {
  std::vector<TransformElement> elements = t.elements;
  if (elements.empty()) elements.push_back(TransformElement::affine({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
  std::optional<Grid> grid = reference ? std::optional<Grid>(*reference) : t.domain ? t.domain : elastix_reference_grid(t);
  if (!grid) {
    grid = Grid{};
    grid->dims = {1, 1, 1};
    ctx.log("warning: '" + path.string() + "': an affine transform has no grid of its own, so the output grid written "
            "(Size/Spacing/Origin) is one voxel at the origin\nhelp: give transformix points (-def points.txt) or "
            "write the transform with a reference grid");
  }
  bool flat = planar_grid(*grid);
  for (const auto& e : elements) flat = flat && planar(e);
  const int d = flat ? 2 : 3;
  const auto paths = elastix_chain_paths(path, elements.size());
  std::vector<ElementFile> files(elements.size());
  const std::string common_tail =
      elastix_line("HowToCombineTransforms", {"\"Compose\""}) + elastix_line("UseBinaryFormatForTransformationParameters", {"\"false\""}) +
      elastix_numbers_line("FixedImageDimension", {double(d)}) + elastix_numbers_line("MovingImageDimension", {double(d)}) +
      elastix_line("FixedInternalImagePixelType", {"\"float\""}) + elastix_line("MovingInternalImagePixelType", {"\"float\""}) +
      geometry_lines(*grid, d, "") + elastix_line("UseDirectionCosines", {"\"true\""}) + elastix_line("ResampleInterpolator", {"\"FinalBSplineInterpolator\""}) +
      elastix_line("FinalBSplineInterpolationOrder", {"3"}) + elastix_line("Resampler", {"\"DefaultResampler\""}) +
      elastix_line("DefaultPixelValue", {"0"}) + elastix_line("ResultImageFormat", {"\"mha\""}) +
      elastix_line("ResultImagePixelType", {"\"float\""}) + elastix_line("CompressResultImage", {"\"false\""});
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const auto& e = elements[i];
    ElementFile& f = files[i];
    f.text = "// written by morphflow: element " + std::to_string(i) + " of " + std::to_string(elements.size()) +
             " (the chain's first element is the deepest InitialTransformParametersFileName)\n";
    switch (e.kind) {
      case TransformElement::Kind::Affine: f.text += affine_text(e.matrix, d); break;
      case TransformElement::Kind::BSpline:
        for (int a = 0; a < d; ++a)
          if (e.bspline->lattice.dims[a] < 2)
            throw Error("cannot write element " + std::to_string(i) + " as a 3D elastix BSplineTransform: its lattice has " +
                            "one control layer on axis " + std::to_string(a) + " (a 2D registration's)",
                        "only a chain of planar elements (2D lattices, affines that leave z alone) is written, as a 2D file");
        f.text += bspline_text(*e.bspline, d);
        break;
      case TransformElement::Kind::Displacement: {
        f.field_path = fs::path(paths[i]).replace_extension(".field.mha");
        f.text += elastix_line("Transform", {"\"DeformationFieldTransform\""}) + elastix_line("NumberOfParameters", {"0"}) +
                  elastix_line("DeformationFieldFileName", {elastix_quoted(absolute_path(f.field_path).string())}) +
                  elastix_line("DeformationFieldInterpolationOrder", {"1"});
        Volume v{e.field->grid, 3, e.field->data};
        for (std::size_t k = 0; k + 2 < v.data.size(); k += 3) v.data[k] = -v.data[k], v.data[k + 1] = -v.data[k + 1];
        f.field = std::move(v);
        break;
      }
    }
    f.text += elastix_line("InitialTransformParametersFileName",
                           {i == 0 ? std::string("\"NoInitialTransform\"") : elastix_quoted(absolute_path(paths[i - 1]).string())});
    f.text += common_tail;
  }
  // Every file is written under a temporary name before the first rename (the innermost call, file 0),
  // and the given path is renamed last.
  std::function<void(std::size_t)> write_from = [&](std::size_t i) {
    write_atomically(paths[i], ".txt", [&](const fs::path& tmp) {
      {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << files[i].text;
        out.close();
        if (!out) throw Error("cannot write '" + paths[i].string() + "'", "check the disk space and that the folder is writable");
      }
      const auto rest = [&] {
        if (i > 0) write_from(i - 1);
      };
      if (!files[i].field) return rest();
      write_atomically(files[i].field_path, ".mha", [&](const fs::path& tmp_field) {
        write_metaimage(*files[i].field, tmp_field);
        rest();
      });
    });
  };
  write_from(elements.size() - 1);
}

}  // namespace mf::nodes::io
