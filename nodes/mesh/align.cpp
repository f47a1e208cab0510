#include "nodes/mesh/align.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "framework/param.h"
#include "nodes/mesh/surface_locator.h"

namespace mf::nodes::mesh {

namespace {

using Point = std::array<double, 3>;
constexpr Affine kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

Eigen::Matrix3Xd columns(const std::vector<Point>& points) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) << points[i][0], points[i][1], points[i][2];
  return m;
}

Affine from_matrix(const Eigen::Matrix<double, 3, 4>& m) {
  Affine a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a[4 * r + c] = m(r, c);
  return a;
}

Eigen::Matrix3d linear_part(const Affine& a) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a[4 * r + c];
  return m;
}

// Mean and covariance of points (weights 1) — the principal axes start.
std::pair<Eigen::Vector3d, Eigen::Matrix3d> moments(const Eigen::Matrix3Xd& x) {
  const Eigen::Vector3d mean = x.rowwise().mean();
  const Eigen::Matrix3Xd centred = x.colwise() - mean;
  return {mean, centred * centred.transpose() / static_cast<double>(x.cols())};
}

struct IcpResult {
  Affine map;
  double mean = 0, rms_kept = 0, max = 0;
  int iterations = 0;
};

// Point-to-point ICP (Besl & McKay 1992) with trimming (Chetverikov 2002): the worst `trim` of the matches
// are left out of each fit, so parts of the set the surface lacks do not drag the map.
IcpResult icp(const std::vector<Point>& x, const SurfaceLocator& surface, Affine map, const AlignParams& p,
              const Context& ctx) {
  const auto n = x.size();
  const auto kept = std::max<std::size_t>(4, static_cast<std::size_t>(std::ceil((1 - p.trim_fraction) * static_cast<double>(n))));
  std::vector<Point> moved(n), matched(n);
  std::vector<double> distance(n);
  std::vector<std::size_t> order(n);
  IcpResult r;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0;; ++it) {
    ctx.check_cancelled();
    parallel_for(0, static_cast<std::int64_t>(n), 256, [&](std::int64_t lo, std::int64_t hi) {
      for (auto i = lo; i < hi; ++i) {
        moved[i] = map_point(map, x[i]);
        const auto hit = surface.nearest(moved[i]);
        matched[i] = hit.point;
        distance[i] = hit.distance;
      }
    });
    r.map = map;
    r.iterations = it;
    r.mean = std::accumulate(distance.begin(), distance.end(), 0.0) / static_cast<double>(n);
    r.max = *std::max_element(distance.begin(), distance.end());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(std::min(kept, n) - 1), order.end(),
                     [&](auto a, auto b) { return distance[a] < distance[b]; });
    std::vector<Point> from, to;
    double sum2 = 0;
    for (std::size_t k = 0; k < std::min(kept, n); ++k) {
      from.push_back(x[order[k]]);
      to.push_back(matched[order[k]]);
      sum2 += distance[order[k]] * distance[order[k]];
    }
    r.rms_kept = std::sqrt(sum2 / static_cast<double>(from.size()));
    if (it == p.iterations || previous - r.mean <= 1e-7 * (1 + r.mean)) return r;
    previous = r.mean;
    map = fit_map(from, to, p.transform);
  }
}

std::string landmark_help() {
  return "landmarks are groups of four numbers: a 0-based node index (the .vtu point id) and the world point "
         "(mm, RAS) it should land on, e.g. [120, 0.5, 82, -31, ...]";
}

}  // namespace

std::array<double, 3> map_point(const Affine& m, const std::array<double, 3>& x) {
  return {m[0] * x[0] + m[1] * x[1] + m[2] * x[2] + m[3], m[4] * x[0] + m[5] * x[1] + m[6] * x[2] + m[7],
          m[8] * x[0] + m[9] * x[1] + m[10] * x[2] + m[11]};
}

Affine fit_map(const std::vector<Point>& from, const std::vector<Point>& to, const std::string& kind) {
  const Eigen::Matrix3Xd a = columns(from), b = columns(to);
  const auto needed = kind == "affine" ? 4 : 3;
  const Eigen::Matrix3Xd centred = a.colwise() - a.rowwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  const double tolerance = 1e-9 * std::max(spread[0], 1e-300);
  const bool degenerate = kind == "affine" ? spread[2] <= tolerance : spread[1] <= tolerance;
  if (a.cols() < needed || degenerate)
    throw Error(std::string(kind == "affine" ? "an " : "a ") + kind + " map needs at least " + std::to_string(needed) + " point pairs that are not all " +
                    (kind == "affine" ? "in one plane" : "on one line") + " (" + std::to_string(a.cols()) + " given)",
                "give more, or more spread out, landmarks");
  if (kind != "affine")
    return from_matrix(Eigen::umeyama(a, b, kind == "similarity").topRows<3>());
  Eigen::MatrixXd design(a.cols(), 4);
  design.leftCols<3>() = a.transpose();
  design.col(3).setOnes();
  const Eigen::MatrixXd solution = design.colPivHouseholderQr().solve(b.transpose());  // 4 x 3
  return from_matrix(solution.transpose());
}

AlignOut align_run(const AlignIn& in, const AlignParams& p, const Context& ctx) {
  const Mesh& mesh = *in.mesh;
  const auto set = mesh.node_sets.find(p.set);
  if (set == mesh.node_sets.end() || set->second.empty())
    throw Error("the mesh has no (or an empty) node set '" + p.set + "' to align",
                "label the nodes first (mesh.label_nodes) or name another set in param 'set'");
  std::vector<Point> x;
  for (auto n : set->second) x.push_back(mesh.points[n]);
  const SurfaceLocator surface(*in.surface);

  // Units: a rigid map cannot fix a mesh given in metres where mm are expected.
  const auto [set_mean, set_cov] = moments(columns(x));
  const auto [surface_mean, surface_cov] = moments(columns(in.surface->points));
  const double set_size = std::sqrt(set_cov.trace()), surface_size = std::sqrt(surface_cov.trace());
  if (p.transform == "rigid" && (set_size * 100 < surface_size || set_size > 100 * surface_size))
    throw Error("node set '" + p.set + "' spreads " + param_text(set_size) + " mm about its centre, the surface " +
                    param_text(surface_size) + " mm: the mesh is about " + param_text(std::round(surface_size / set_size)) +
                    "x smaller than the surface (or larger), which a rigid map cannot change",
                "read the mesh in its units (e.g. option units: m for a model in metres) or use transform: similarity");

  if (p.landmarks.size() % 4 != 0)
    throw Error("param 'landmarks' has " + std::to_string(p.landmarks.size()) + " numbers, not a multiple of 4",
                landmark_help());
  std::vector<Point> marks_from, marks_to;
  for (std::size_t i = 0; i < p.landmarks.size(); i += 4) {
    const double index = p.landmarks[i];
    if (index != std::floor(index) || index < 0 || index >= static_cast<double>(mesh.points.size()))
      throw Error("landmark " + std::to_string(i / 4 + 1) + " names node " +
                      (index == std::floor(index) && std::abs(index) < 9e15 ? std::to_string(static_cast<std::int64_t>(index)) : param_text(index)) +
                      ", but the mesh has nodes 0.." +
                      std::to_string(mesh.points.size() - 1),
                  landmark_help());
    marks_from.push_back(mesh.points[static_cast<std::size_t>(index)]);
    marks_to.push_back({p.landmarks[i + 1], p.landmarks[i + 2], p.landmarks[i + 3]});
  }

  // The starts: the landmarks' map, or the principal axes in their 4 right-handed sign choices.
  std::vector<Affine> starts;
  if (p.start == "current") {
    if (!marks_from.empty())
      throw Error("param 'start' is 'current' but landmarks are given", "give one of them: start: auto uses the landmarks");
    starts.push_back(kIdentity);
  } else if (!marks_from.empty()) {
    starts.push_back(fit_map(marks_from, marks_to, p.transform));
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(set_cov), et(surface_cov);
    const double scale = p.transform == "rigid" ? 1.0 : surface_size / set_size;
    for (int flip = 0; flip < 8; ++flip) {
      const Eigen::Vector3d signs(flip & 1 ? -1 : 1, flip & 2 ? -1 : 1, flip & 4 ? -1 : 1);
      const Eigen::Matrix3d r = et.eigenvectors() * signs.asDiagonal() * es.eigenvectors().transpose();
      if (r.determinant() < 0) continue;  // a mirror image, not a rotation
      Eigen::Matrix<double, 3, 4> m;
      m.leftCols<3>() = scale * r;
      m.col(3) = surface_mean - scale * r * set_mean;
      starts.push_back(from_matrix(m));
    }
  }
  AlignParams no_steps = p;
  no_steps.iterations = 0;
  const double before = icp(x, surface, kIdentity, no_steps, ctx).mean;
  IcpResult best;
  best.mean = std::numeric_limits<double>::infinity();
  double initial = 0;
  for (const auto& start : starts) {
    const double at_start = icp(x, surface, start, no_steps, ctx).mean;
    const IcpResult r = icp(x, surface, start, p, ctx);
    if (r.rms_kept < best.rms_kept || !std::isfinite(best.mean)) best = r, initial = at_start;
  }

  auto out = std::make_shared<Mesh>(mesh);
  for (auto& point : out->points) point = map_point(best.map, point);
  auto stats = std::make_shared<Scalars>();
  stats->set("distance_before", before, "mm")
      .set("distance_start", initial, "mm")
      .set("distance_mean", best.mean, "mm")
      .set("distance_rms_kept", best.rms_kept, "mm")
      .set("distance_max", best.max, "mm")
      .set("scale", std::cbrt(linear_part(best.map).determinant()))
      .set("iterations", best.iterations)
      .set("nodes", static_cast<double>(x.size()));
  if (!marks_from.empty()) {
    double sum = 0;
    for (std::size_t i = 0; i < marks_from.size(); ++i) {
      const auto y = map_point(best.map, marks_from[i]);
      sum += std::hypot(y[0] - marks_to[i][0], y[1] - marks_to[i][1], y[2] - marks_to[i][2]);
    }
    stats->set("landmark_error_mean", sum / static_cast<double>(marks_from.size()), "mm");
  }
  return {out, stats};
}

NodeType align_node() {
  return NodeSpec<AlignIn, AlignOut, AlignParams>("mesh.align", 1)
      .doc("Maps a mesh rigidly, by a similarity or affinely so that a node set lies on a surface: trimmed "
           "point-to-point ICP on exact closest points, started from landmark pairs (least squares, Umeyama) or, "
           "without landmarks, from the principal axes of the set and the surface (4 right-handed sign choices, "
           "the best kept; this start suits a set and a surface of the same shape, e.g. a whole-head model).")
      .input("mesh", &AlignIn::mesh, "volume mesh (its node set 'set' is matched; every node moves)")
      .input("surface", &AlignIn::surface, "target surface, world mm (e.g. image.isosurface of the atlas image)")
      .output("mesh", &AlignOut::mesh, "the mapped mesh (same topology, sets and data)")
      .output("stats", &AlignOut::stats,
              "distance_before (unmoved), distance_start (after the start), distance_mean / distance_max (mean "
              "and max node-to-surface distance of the set at the end), distance_rms_kept (over the kept matches), "
              "scale (cube root of the determinant), iterations, nodes, landmark_error_mean (mm)")
      .param("set", &AlignParams::set, "", any_value(), "node set matched to the surface")
      .choice("transform", &AlignParams::transform, {"rigid", "similarity", "affine"},
              "rigid: rotation + translation; similarity: and one scale (a model in other units or of another "
              "size); affine: 12 parameters")
      .param("landmarks", &AlignParams::landmarks, "mm", any_value(),
             "start: groups of node index (0-based, the .vtu point id), x, y, z (world mm, RAS) — at least 3 pairs "
             "(4 for affine); none: principal axes")
      .choice("start", &AlignParams::start, {"auto", "current"},
              "auto: from the landmarks when given, else from the principal axes; current: from the mesh as it is "
              "(a mesh already roughly in place, e.g. after an earlier mesh.align)")
      .param("iterations", &AlignParams::iterations, "", in_range(0, 10000), "ICP iterations at most")
      .param("trim_fraction", &AlignParams::trim_fraction, "", in_range(0, 0.9),
             "fraction of the worst matches left out of each fit (parts of the set the surface lacks)")
      .run(&align_run);
}

}  // namespace mf::nodes::mesh
