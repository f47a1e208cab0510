#include "nodes/io/elastix_transform.h"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "framework/registry.h"
#include "nodes/io/elastix_parameters.h"
#include "nodes/io/metaimage.h"
#include "nodes/io/nifti.h"
#include "nodes/io/text_lines.h"

namespace mf::nodes::io {

namespace {

namespace fs = std::filesystem;

// ITK's LPS and our RAS differ by negating x and y (points, directions, vectors); a point map A becomes F A F.
constexpr double kFlip[3] = {-1, -1, 1};

enum class Kind { Affine, Euler, Similarity, Translation, BSpline, Field };

const char* const kKinds =
    "AffineTransform, EulerTransform, SimilarityTransform, TranslationTransform, BSplineTransform, "
    "RecursiveBSplineTransform, DeformationFieldTransform";

// One file of the chain, checked: its kind, its dimension and, for a field, where the field file is.
struct Link {
  ElastixParameters file;
  Kind kind = Kind::Affine;
  int dim = 3;
  fs::path field_path;
};

// Parameters a linear kind needs in `dim` dimensions.
std::int64_t linear_parameter_count(Kind kind, int dim) {
  switch (kind) {
    case Kind::Affine: return dim * dim + dim;
    case Kind::Euler: return dim == 3 ? 6 : 3;
    case Kind::Similarity: return dim == 3 ? 7 : 4;
    case Kind::Translation: return dim;
    default: return 0;
  }
}

Kind kind_of(const ElastixParameters& f) {
  const std::string name = f.text("Transform");
  if (name == "AffineTransform") return Kind::Affine;
  if (name == "EulerTransform") return Kind::Euler;
  if (name == "SimilarityTransform") return Kind::Similarity;
  if (name == "TranslationTransform") return Kind::Translation;
  if (name == "BSplineTransform" || name == "RecursiveBSplineTransform") return Kind::BSpline;
  if (name == "DeformationFieldTransform") return Kind::Field;
  f.fail("Transform", "\"" + name + "\" is a transform kind morphflow does not read",
         std::string("morphflow reads ") + kKinds + "; rerun elastix with one of them");
}

// A file name from a key, resolved without the working directory (see the header).
fs::path resolve(const ElastixParameters& f, std::string_view key, const std::string& name) {
  const fs::path given(name), folder = f.path().parent_path();
  std::vector<fs::path> tried;
  if (given.is_absolute()) tried.push_back(given);
  else tried.push_back(folder / given);
  if (given.has_filename() && tried.front() != folder / given.filename()) tried.push_back(folder / given.filename());
  std::error_code ec;
  for (const auto& p : tried)
    if (fs::is_regular_file(p, ec)) return p;
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "'" : ", '") + p.string() + "'";
  f.fail(key, "names \"" + name + "\", which is not there (looked for " + list + ")",
         "keep the chain's files together in one folder, or give an absolute path in the file");
}

Link check(ElastixParameters file) {
  Link link;
  link.file = std::move(file);
  const ElastixParameters& f = link.file;
  link.kind = kind_of(f);
  link.dim = static_cast<int>(f.integer("FixedImageDimension", 2, 3));
  if (f.has("MovingImageDimension") && f.integer("MovingImageDimension", 1, 1000) != link.dim)
    f.fail("MovingImageDimension", "differs from FixedImageDimension " + std::to_string(link.dim),
           "morphflow reads transforms between spaces of one dimension");
  const std::string combine = f.text("HowToCombineTransforms", "Compose");
  if (combine == "Add")
    f.fail("HowToCombineTransforms", "\"Add\" (T_initial(x) + T_current(x) - x) is not a chain morphflow can hold",
           "rerun elastix with (HowToCombineTransforms \"Compose\"), its default");
  if (combine != "Compose")
    f.fail("HowToCombineTransforms", "\"" + combine + "\" is neither \"Compose\" nor \"Add\"", "write \"Compose\"");
  if (f.boolean("UseBinaryFormatForTransformationParameters", false))
    f.fail("UseBinaryFormatForTransformationParameters", "\"true\": the parameters are in a binary .dat file",
           "rerun elastix with (UseBinaryFormatForTransformationParameters \"false\")");
  const int d = link.dim;
  const std::int64_t n = f.integer("NumberOfParameters", 0, std::int64_t(1) << 40);
  std::int64_t expected = linear_parameter_count(link.kind, d);
  if (link.kind == Kind::BSpline) {
    const std::int64_t cubic = 3;
    if (f.integer("BSplineTransformSplineOrder", 0, 5, &cubic) != 3)
      f.fail("BSplineTransformSplineOrder", "is not 3", "morphflow reads cubic B-spline transforms only");
    if (f.boolean("UseCyclicTransform", false))
      f.fail("UseCyclicTransform", "is \"true\"", "morphflow reads non-cyclic B-spline transforms only");
    const auto size = f.numbers("GridSize", d);
    std::uint64_t points = 1;
    for (int a = 0; a < d; ++a) {
      if (size[a] != std::floor(size[a]) || size[a] < 4 || size[a] > 1e6)
        f.fail("GridSize", "has " + elastix_number(size[a]) + " control points on axis " + std::to_string(a),
               "a cubic B-spline grid has a whole number of at least 4 control points per axis");
      points *= static_cast<std::uint64_t>(size[a]);
    }
    expected = static_cast<std::int64_t>(points) * d;
    for (double s : f.numbers("GridSpacing", d))
      if (!(s > 0)) f.fail("GridSpacing", "has a spacing that is not positive", "give control spacings in mm, above 0");
    f.numbers("GridOrigin", d);
    f.numbers("GridIndex", d, std::vector<double>(d, 0.0));
    Eigen::MatrixXd dir = Eigen::MatrixXd::Identity(d, d);
    if (f.has("GridDirection")) {
      const auto v = f.numbers("GridDirection", d * d);
      for (int c = 0; c < d; ++c)
        for (int r = 0; r < d; ++r) dir(r, c) = v[d * c + r];
    }
    if (std::abs(dir.determinant()) < 1e-9)
      f.fail("GridDirection", "is singular", "give each grid axis's unit direction in turn");
    require_memory(checked_product({points, 3, sizeof(double)}), f.where("GridSize") + " (a B-spline grid of " +
                                                                     std::to_string(points) + " control points)");
  } else if (link.kind == Kind::Field) {
    const std::int64_t nearest = 0;  // elastix's default
    if (f.integer("DeformationFieldInterpolationOrder", 0, 1, &nearest) != 1)
      f.fail("DeformationFieldInterpolationOrder", "is 0 (nearest neighbour), elastix's default",
             "morphflow interpolates fields linearly: set (DeformationFieldInterpolationOrder 1) in the file");
    link.field_path = resolve(f, "DeformationFieldFileName", f.text("DeformationFieldFileName"));
    expected = n;  // elastix writes 0; the field file holds the values
  } else {
    f.numbers("CenterOfRotationPoint", d, std::vector<double>(d, 0.0));
    if (link.kind == Kind::Euler && d == 3) f.boolean("ComputeZYX", false);
  }
  if (n != expected)
    f.fail("NumberOfParameters", "= " + std::to_string(n) + ", but a " + std::to_string(d) + "D " + f.text("Transform") +
                                     (link.kind == Kind::BSpline ? " on this GridSize" : "") + " has " + std::to_string(expected),
           "the file is damaged or was edited: take the TransformParameters file elastix wrote");
  if (link.kind != Kind::Field) {
    const auto* e = f.find("TransformParameters");
    if (!e) f.fail("TransformParameters", "is missing", "a TransformParameters file that elastix wrote has it");
    if (static_cast<std::int64_t>(e->values.size()) != n)
      f.fail("TransformParameters", "has " + std::to_string(e->values.size()) + " values, but NumberOfParameters is " +
                                        std::to_string(n),
             "the file is damaged or was edited: take the TransformParameters file elastix wrote");
  }
  return link;
}

// 3x3 rotation about each axis, as ITK's Euler3DTransform (angles in radians).
Eigen::Matrix3d euler_matrix(double rx, double ry, double rz, bool zyx) {
  const Eigen::Matrix3d x = Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d y = Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d z = Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return zyx ? Eigen::Matrix3d(z * y * x) : Eigen::Matrix3d(z * x * y);
}

// ITK's versor from its vector part (the unit quaternion's w >= 0 completes it).
Eigen::Matrix3d versor_matrix(double vx, double vy, double vz) {
  double norm = std::sqrt(vx * vx + vy * vy + vz * vz);
  if (norm >= 1.0 - 1e-10) {
    const double s = 1.0 / (norm + 1e-10 * norm);
    vx *= s, vy *= s, vz *= s;
    norm *= s;
  }
  const double w = std::sqrt(std::max(0.0, 1 - norm * norm));
  return Eigen::Quaterniond(w, vx, vy, vz).toRotationMatrix();
}

TransformElement linear_element(const Link& link) {
  const ElastixParameters& f = link.file;
  const int d = link.dim;
  const auto p = f.numbers("TransformParameters", static_cast<std::size_t>(linear_parameter_count(link.kind, d)));
  const auto c = f.numbers("CenterOfRotationPoint", d, std::vector<double>(d, 0.0));
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();  // LPS, y = a (x - c) + c + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < d; ++i) centre[i] = c[i];
  const auto rot2 = [](double angle) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    m.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(angle).toRotationMatrix();
    return m;
  };
  switch (link.kind) {
    case Kind::Affine:
      for (int r = 0; r < d; ++r)
        for (int k = 0; k < d; ++k) a(r, k) = p[d * r + k];
      for (int i = 0; i < d; ++i) t[i] = p[d * d + i];
      break;
    case Kind::Euler:
      if (d == 3) a = euler_matrix(p[0], p[1], p[2], f.boolean("ComputeZYX", false)), t = {p[3], p[4], p[5]};
      else a = rot2(p[0]), t = {p[1], p[2], 0};
      break;
    case Kind::Similarity:
      if (d == 3) a = p[6] * versor_matrix(p[0], p[1], p[2]), t = {p[3], p[4], p[5]};
      else a = rot2(p[1]), a.topLeftCorner<2, 2>() *= p[0], t = {p[2], p[3], 0};
      break;
    case Kind::Translation:
      for (int i = 0; i < d; ++i) t[i] = p[i];
      break;
    default: break;
  }
  const Eigen::Vector3d b = centre + t - a * centre;
  std::array<double, 16> m{};
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) m[4 * r + k] = kFlip[r] * a(r, k) * kFlip[k];
    m[4 * r + 3] = kFlip[r] * b[r];
  }
  m[15] = 1;
  return TransformElement::affine(m);
}

TransformElement bspline_element(const Link& link) {
  const ElastixParameters& f = link.file;
  const int d = link.dim;
  const auto size = f.numbers("GridSize", d), spacing = f.numbers("GridSpacing", d), origin = f.numbers("GridOrigin", d);
  const auto index = f.numbers("GridIndex", d, std::vector<double>(d, 0.0));
  std::vector<double> dir_values(d * d, 0.0);
  for (int a = 0; a < d; ++a) dir_values[d * a + a] = 1;
  if (f.has("GridDirection")) dir_values = f.numbers("GridDirection", d * d);
  Grid g;
  g.dims = {1, 1, 1};
  g.spacing = {1, 1, 1};
  g.direction = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> first{0, 0, 0};  // LPS position of the first control point (GridIndex shifts it)
  for (int a = 0; a < d; ++a) first[a] = origin[a];
  for (int c = 0; c < d; ++c) {
    g.dims[c] = static_cast<std::int64_t>(size[c]);
    g.spacing[c] = spacing[c];
    for (int r = 0; r < d; ++r) {
      g.direction[3 * r + c] = kFlip[r] * dir_values[d * c + r];
      first[r] += dir_values[d * c + r] * spacing[c] * index[c];
    }
  }
  for (int r = 0; r < 3; ++r) g.origin[r] = kFlip[r] * first[r];
  auto field = std::make_shared<BSplineField>(g);
  const std::size_t n = static_cast<std::size_t>(g.voxel_count());
  const auto p = f.numbers("TransformParameters", d * n);
  for (std::size_t v = 0; v < n; ++v)
    for (int c = 0; c < d; ++c) field->coefficients[3 * v + c] = kFlip[c] * p[c * n + v];
  return TransformElement::ffd(field);
}

TransformElement field_element(const Link& link) {
  const fs::path& path = link.field_path;
  const bool nifti = path_has_extension(path, ".nii") || path_has_extension(path, ".nii.gz");
  Volume v = nifti ? read_nifti(path) : read_metaimage(path);
  if (v.components != link.dim)
    link.file.fail("DeformationFieldFileName", "names '" + path.string() + "', which holds " + std::to_string(v.components) +
                                                   " components per voxel; a " + std::to_string(link.dim) + "D field needs " +
                                                   std::to_string(link.dim),
                   "give the displacement field elastix or transformix wrote");
  auto field = std::make_shared<Field>(v.grid);
  const std::size_t n = static_cast<std::size_t>(v.grid.voxel_count());
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < link.dim; ++c)
      field->data[3 * i + c] = static_cast<float>(kFlip[c] * v.data[link.dim * i + c]);
  return TransformElement::displacement(field);
}

// ---- writing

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

// Size/Index/Spacing/Origin/Direction of the output grid, in LPS.
std::string grid_lines(const Grid& g, int d) {
  std::vector<double> size, index, spacing, origin, direction;
  for (int c = 0; c < d; ++c) {
    size.push_back(static_cast<double>(g.dims[c]));
    index.push_back(0);
    spacing.push_back(g.spacing[c]);
    origin.push_back(kFlip[c] * g.origin[c]);
    for (int r = 0; r < d; ++r) direction.push_back(kFlip[r] * g.direction[3 * r + c]);
  }
  return elastix_numbers_line("Size", size) + elastix_numbers_line("Index", index) + elastix_numbers_line("Spacing", spacing) +
         elastix_numbers_line("Origin", origin) + elastix_numbers_line("Direction", direction) +
         elastix_line("UseDirectionCosines", {"\"true\""});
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
  std::vector<double> size, index, spacing, origin, direction;
  for (int c = 0; c < d; ++c) {
    size.push_back(static_cast<double>(g.dims[c]));
    index.push_back(0);
    spacing.push_back(g.spacing[c]);
    origin.push_back(kFlip[c] * g.origin[c]);
    for (int r = 0; r < d; ++r) direction.push_back(kFlip[r] * g.direction[3 * r + c]);
  }
  return elastix_line("Transform", {"\"BSplineTransform\""}) + elastix_numbers_line("NumberOfParameters", {double(p.size())}) +
         elastix_numbers_line("TransformParameters", p) + elastix_numbers_line("GridSize", size) +
         elastix_numbers_line("GridIndex", index) + elastix_numbers_line("GridSpacing", spacing) +
         elastix_numbers_line("GridOrigin", origin) + elastix_numbers_line("GridDirection", direction) +
         elastix_line("BSplineTransformSplineOrder", {"3"}) + elastix_line("UseCyclicTransform", {"\"false\""});
}

fs::path absolute_path(const fs::path& p) { return fs::absolute(p).lexically_normal(); }


}  // namespace

std::shared_ptr<Transform> read_elastix_transform(const fs::path& path, const Context& ctx) {
  // First every file of the chain, checked; then the elements (the big allocations).
  std::vector<Link> chain;  // the given file first
  std::set<fs::path> seen;
  fs::path current = path;
  while (true) {
    std::error_code ec;
    fs::path key = fs::weakly_canonical(current, ec);
    if (ec) key = fs::absolute(current).lexically_normal();
    if (!seen.insert(key).second)
      chain.back().file.fail("InitialTransformParametersFileName", "leads back to '" + current.string() + "': the chain loops",
                             "end the chain with (InitialTransformParametersFileName \"NoInitialTransform\")");
    if (static_cast<int>(chain.size()) == kMaxElastixChain)
      chain.back().file.fail("InitialTransformParametersFileName",
                             "continues a chain of more than " + std::to_string(kMaxElastixChain) + " transforms",
                             "compose the transforms into fewer files (e.g. transformix -def all for one field)");
    chain.push_back(check(ElastixParameters::read(current)));
    const ElastixParameters& f = chain.back().file;
    if (chain.size() > 1 && chain.back().dim != chain.front().dim)
      f.fail("FixedImageDimension", "is " + std::to_string(chain.back().dim) + " but '" + path.string() + "' is " +
                                        std::to_string(chain.front().dim) + "D",
             "every transform of a chain has the same dimension");
    const std::string next = f.text("InitialTransformParametersFileName", "NoInitialTransform");
    if (next == "NoInitialTransform") break;
    std::int64_t index = 0;
    if (parse_int(next, index))
      f.fail("InitialTransformParametersFileName", "is an index into elastix's in-memory parameter maps, not a file",
             "write the transforms to files with elastix and name the file here");
    current = resolve(f, "InitialTransformParametersFileName", next);
  }
  for (const auto& link : chain)
    if (!link.file.boolean("UseDirectionCosines", true)) {
      ctx.log("warning: " + link.file.where("UseDirectionCosines") +
              ": (UseDirectionCosines \"false\"): elastix ignored the images' orientations, so the transform is right "
              "only for images whose direction is the identity\nhelp: rerun elastix with (UseDirectionCosines \"true\")");
      break;
    }
  auto t = std::make_shared<Transform>();
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    switch (it->kind) {
      case Kind::BSpline: t->elements.push_back(bspline_element(*it)); break;
      case Kind::Field: t->elements.push_back(field_element(*it)); break;
      default: t->elements.push_back(linear_element(*it)); break;
    }
  }
  return t;
}

std::vector<fs::path> elastix_chain_paths(const fs::path& path, std::size_t n) {
  std::vector<fs::path> out;
  const fs::path stem = path.parent_path() / path.stem();
  for (std::size_t i = 0; i + 1 < n; ++i) out.push_back(fs::path(stem.string() + "." + std::to_string(i) + ".txt"));
  out.push_back(path);
  return out;
}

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
  std::optional<Grid> grid = reference ? std::optional<Grid>(*reference) : elastix_reference_grid(t);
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
      grid_lines(*grid, d) + elastix_line("ResampleInterpolator", {"\"FinalBSplineInterpolator\""}) +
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
