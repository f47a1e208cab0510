#include "nodes/mesh/warp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace mf::nodes::mesh {

namespace {

using Point = std::array<double, 3>;

// Index slack when testing a node against the grid's extent, in voxels (a node on the boundary is in).
constexpr double kIndexSlack = 1e-6;

std::string mm(const Point& x) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << x[0] << ", " << x[1] << ", " << x[2] << ") mm";
  return s.str();
}

double diagonal(const Point& lo, const Point& hi) {
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

// The help of the "nodes outside" error; it says so when the mesh looks like it is in metres.
// Empty unless the mesh's bounding box is over 100x smaller than the domain's: then what that suggests.
std::string units_problem(const std::vector<Point>& points, const Grid& grid) {
  Point lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto& x : points)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
  const double mesh_size = diagonal(lo, hi);
  double grid_size = 0;
  for (int a = 0; a < 3; ++a) grid_size += std::pow(grid.spacing[a] * static_cast<double>(grid.dims[a]), 2);
  grid_size = std::sqrt(grid_size);
  if (!(mesh_size > 0 && mesh_size * 100 < grid_size)) return {};
  std::ostringstream s;
  s.precision(3);
  s << "the mesh's bounding box (diagonal " << mesh_size << ") is " << grid_size / mesh_size
    << "x smaller than the domain (diagonal " << grid_size << " mm)";
  return s.str();
}

const char* const kUnitsHelp = "a mesh in metres? read it with options: {units: m} (or {scale: 1000})";

std::string outside_help(const std::vector<Point>& points, const Grid& grid) {
  const std::string units = units_problem(points, grid);
  if (!units.empty()) return units + ": " + kUnitsHelp;
  return "align the mesh to the atlas (fixed) image first, or set outside: keep to move these nodes with "
         "the exact transform anyway";
}

// u(x) at every listed node by trilinear interpolation of the chain's displacement at the voxel centres
// of `grid` (float32, as transform.to_field stores it). Only the 8 centres around each node are sampled,
// which gives the dense field's interpolation without sampling the whole grid; a node in the outer
// half-voxel uses the centres one layer beyond the grid, sampled the same way.
void displace_by_field(const Transform& t, const Grid& grid, std::vector<Point>& points,
                       const std::vector<std::size_t>& which) {
  if (which.empty()) return;
  const IndexMap map(grid);
  const std::int64_t nx = grid.dims[0] + 2, ny = grid.dims[1] + 2;  // centres -1 .. dims on each axis
  const auto key = [&](std::int64_t i, std::int64_t j, std::int64_t k) { return (i + 1) + nx * ((j + 1) + ny * (k + 1)); };
  std::vector<std::array<std::int64_t, 3>> base(which.size());
  std::vector<std::array<double, 3>> frac(which.size());
  std::vector<std::int64_t> keys;
  keys.reserve(8 * which.size());
  for (std::size_t n = 0; n < which.size(); ++n) {
    const auto idx = map(points[which[n]]);
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(idx[a]);
      base[n][a] = static_cast<std::int64_t>(f);
      frac[n][a] = idx[a] - f;
    }
    for (int c = 0; c < 8; ++c) keys.push_back(key(base[n][0] + (c & 1), base[n][1] + ((c >> 1) & 1), base[n][2] + (c >> 2)));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<std::array<float, 3>> u(keys.size());
  const TransformSampler chain(t);
  parallel_for(0, static_cast<std::int64_t>(keys.size()), 256, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      const std::int64_t i = keys[v] % nx - 1, j = (keys[v] / nx) % ny - 1, k = keys[v] / (nx * ny) - 1;
      const auto x = grid.to_world({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
      const auto y = chain.apply(x);
      for (int a = 0; a < 3; ++a) u[v][a] = static_cast<float>(y[a] - x[a]);
    }
  });
  parallel_for(0, static_cast<std::int64_t>(which.size()), 1024, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t n = lo; n < hi; ++n) {
      std::array<double, 3> d{0, 0, 0};
      for (int c = 0; c < 8; ++c) {
        const int bit[3] = {c & 1, (c >> 1) & 1, c >> 2};
        double w = 1;
        for (int a = 0; a < 3; ++a) w *= bit[a] ? frac[n][a] : 1 - frac[n][a];
        const auto at = std::lower_bound(keys.begin(), keys.end(),
                                         key(base[n][0] + bit[0], base[n][1] + bit[1], base[n][2] + bit[2]));
        const auto& uc = u[static_cast<std::size_t>(at - keys.begin())];
        for (int a = 0; a < 3; ++a) d[a] += w * uc[a];
      }
      auto& x = points[which[n]];
      for (int a = 0; a < 3; ++a) x[a] += d[a];
    }
  });
}

void displace_exactly(const Transform& t, std::vector<Point>& points, const std::vector<std::size_t>& which) {
  const TransformSampler chain(t);
  parallel_for(0, static_cast<std::int64_t>(which.size()), 1024, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t i = lo; i < hi; ++i) points[which[i]] = chain.apply(points[which[i]]);
  });
}

}  // namespace

std::vector<std::size_t> nodes_outside(const std::vector<Point>& points, const Grid& grid) {
  const IndexMap map(grid);
  std::vector<std::size_t> out;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const auto t = map(points[n]);
    for (int a = 0; a < 3; ++a)
      if (!(t[a] >= -0.5 - kIndexSlack && t[a] <= static_cast<double>(grid.dims[a]) - 0.5 + kIndexSlack)) {
        out.push_back(n);
        break;
      }
  }
  return out;
}

WarpOut warp_run(const WarpIn& in, const WarpParams& p, const Context& ctx) {
  const auto& points = in.mesh->points;
  const auto& domain = in.transform->domain;
  const bool by_field = p.sampling == "field";
  if (by_field && !domain)
    throw Error("sampling: field needs the grid the transform was estimated on, and this transform has none",
                "use sampling: exact (the default), or a transform from a registration node (register.affine, "
                "register.ffd_level, register.elastix record their fixed grid)");
  std::vector<std::size_t> outside;
  if (domain) {
    // Checked in every mode: a mesh in other units, or one wholly off the image, is never what was meant.
    const std::string units = units_problem(points, *domain);
    if (!units.empty()) throw Error("the mesh does not fit the transform's domain (" + domain->describe() + "): " + units, kUnitsHelp);
    outside = nodes_outside(points, *domain);
    if (!points.empty() && outside.size() == points.size())
      throw Error("all " + std::to_string(points.size()) + " mesh nodes are outside the transform's domain (" +
                      domain->describe() + "); node 0 is at " + mm(points[0]),
                  "the mesh and the atlas (fixed) image are not in one frame: align the mesh to the image first "
                  "(mesh.align), or check that the right atlas image was registered");
  }
  else ctx.log("mesh.warp: the transform has no domain grid, so no node is checked against a field of view");
  if (!outside.empty() && p.outside == "error") {
    const auto first = outside.front();
    throw Error(std::string(outside.size() == points.size() ? "all " : "") + std::to_string(outside.size()) +
                    " of " + std::to_string(points.size()) + " mesh nodes are outside the transform's domain (" +
                    domain->describe() + "); the first is node " + std::to_string(first) + " (0-based) at " +
                    mm(points[first]),
                outside_help(points, *domain));
  }

  auto mesh = std::make_shared<Mesh>(*in.mesh);
  if (by_field) {
    std::vector<std::size_t> inside;
    inside.reserve(points.size() - outside.size());
    for (std::size_t n = 0, o = 0; n < points.size(); ++n) {
      if (o < outside.size() && outside[o] == n) ++o;
      else inside.push_back(n);
    }
    displace_by_field(*in.transform, *domain, mesh->points, inside);
    displace_exactly(*in.transform, mesh->points, outside);
  } else {
    in.transform->apply_batch(mesh->points);
  }

  double largest = 0, sum = 0;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const double d = std::hypot(mesh->points[n][0] - points[n][0], mesh->points[n][1] - points[n][1],
                                mesh->points[n][2] - points[n][2]);
    largest = std::max(largest, d);
    sum += d;
  }
  auto stats = std::make_shared<Scalars>();
  stats->set("nodes_moved", static_cast<double>(points.size()))
      .set("nodes_outside", static_cast<double>(outside.size()))
      .set("max_displacement", largest, "mm")
      .set("mean_displacement", points.empty() ? 0.0 : sum / static_cast<double>(points.size()), "mm");
  return {mesh, stats};
}

NodeType warp_node() {
  return NodeSpec<WarpIn, WarpOut, WarpParams>("mesh.warp", 1)
      .doc("Moves every mesh node x to T(x), T mapping fixed (atlas) points to moving (patient) points, so an "
           "atlas mesh lands on the patient; connectivity, sets and data arrays are kept (thesis section 4.4).")
      .input("mesh", &WarpIn::mesh, "mesh in the transform's fixed space (the atlas mesh), world mm")
      .input("transform", &WarpIn::transform, "fixed -> moving transform, e.g. a registration's result")
      .output("mesh", &WarpOut::mesh, "the mesh with moved nodes")
      .output("stats", &WarpOut::stats,
              "nodes_moved, nodes_outside (of the transform's domain), max_displacement and "
              "mean_displacement (mm)")
      .choice("sampling", &WarpParams::sampling, {"exact", "field"},
              "exact: the whole chain at every node; field: trilinear interpolation at the nodes of the "
              "dense field on the transform's domain grid (as the thesis), sampling only the voxel "
              "centres next to a node")
      .choice("outside", &WarpParams::outside, {"error", "keep"},
              "nodes outside the domain grid's extent: error names them; keep moves them by the exact "
              "chain and counts them in stats")
      .run(&warp_run);
}

}  // namespace mf::nodes::mesh
