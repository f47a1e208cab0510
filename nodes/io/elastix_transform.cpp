#include "nodes/io/elastix_transform.h"

#include <Eigen/Dense>
#include <cmath>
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

// A grid stated by the keys <prefix>Size, Spacing, Origin, Index, Direction ("Grid" for a B-spline's
// control grid, "" for the output grid), LPS -> RAS.
Grid stated_grid(const ElastixParameters& f, int d, const std::string& prefix) {
  const auto size = f.numbers(prefix + "Size", d), spacing = f.numbers(prefix + "Spacing", d), origin = f.numbers(prefix + "Origin", d);
  const auto index = f.numbers(prefix + "Index", d, std::vector<double>(d, 0.0));
  std::vector<double> dir_values(d * d, 0.0);
  for (int a = 0; a < d; ++a) dir_values[d * a + a] = 1;
  if (f.has(prefix + "Direction")) dir_values = f.numbers(prefix + "Direction", d * d);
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
  return g;
}

TransformElement bspline_element(const Link& link) {
  const ElastixParameters& f = link.file;
  const int d = link.dim;
  const Grid g = stated_grid(f, d, "Grid");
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
  // The named file's output grid (transformix's -def all) is the fixed image the transform was made on.
  const ElastixParameters& last = chain.front().file;
  if (last.has("Size") && last.has("Spacing") && last.has("Origin")) {
    t->domain = stated_grid(last, chain.front().dim, "");
    if (t->domain->voxel_count() <= 1) t->domain.reset();  // a placeholder, as ours for an affine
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

}  // namespace mf::nodes::io
