#include "nodes/mesh/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "nodes/mesh/boundary.h"
#include "nodes/mesh/surface_locator.h"
#include "nodes/mesh/warp.h"

namespace mf::nodes::mesh {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string set_names(const Mesh& m) {
  if (m.node_sets.empty()) return "the mesh has no node sets";
  std::string names = "its node sets are";
  for (const auto& [name, nodes] : m.node_sets) names += " '" + name + "'";
  return names;
}

void put_point_array(Mesh& mesh, const std::string& name, std::vector<double> values) {
  auto it = std::find_if(mesh.point_data.begin(), mesh.point_data.end(), [&](const auto& a) { return a.name == name; });
  if (it == mesh.point_data.end()) it = mesh.point_data.insert(mesh.point_data.end(), DataArray{name, 1, {}});
  it->components = 1;
  it->values = std::move(values);
}

// Value at fraction q of the sorted sample (linear between order statistics, Hyndman & Fan type 7).
double quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (at - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// The nearest surface points of `queries`, exactly as one index over the whole surface gives them, but
// with the index built only over the triangles near the queries: a face mesh's few hundred skin nodes
// against a whole head's skin (320k triangles, whose index was most of an incremental rerun). Kept: the
// triangles meeting the queries' box grown by `reach`, and by the largest triangle beyond it, so that each
// kept triangle meeting the inner box has all its neighbours (and so its pseudo-normals). A hit no
// farther than the inner box's faces is exact (every other triangle lies beyond them); any other query
// is answered by the whole surface's index.
std::vector<SurfaceHit> nearest_points(const Surface& surface, const std::vector<std::array<double, 3>>& queries) {
  std::vector<SurfaceHit> hits(queries.size());
  if (queries.empty()) return hits;
  constexpr double kReach = 10;  // mm: the distances measured are a few mm
  std::array<double, 3> lo = queries[0], hi = queries[0];
  for (const auto& q : queries)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], q[a] - kReach), hi[a] = std::max(hi[a], q[a] + kReach);
  double largest = 0;
  for (const auto& t : surface.triangles)
    for (int a = 0; a < 3; ++a) {
      const double x0 = surface.points[t[0]][a], x1 = surface.points[t[1]][a], x2 = surface.points[t[2]][a];
      largest = std::max(largest, std::max({x0, x1, x2}) - std::min({x0, x1, x2}));
    }
  Surface near;
  near.points = surface.points;
  for (const auto& t : surface.triangles) {
    bool meets = true;
    for (int a = 0; a < 3 && meets; ++a) {
      const double x0 = surface.points[t[0]][a], x1 = surface.points[t[1]][a], x2 = surface.points[t[2]][a];
      meets = std::max({x0, x1, x2}) >= lo[a] - largest && std::min({x0, x1, x2}) <= hi[a] + largest;
    }
    if (meets) near.triangles.push_back(t);
  }
  std::vector<std::size_t> redo;
  if (!near.triangles.empty() && near.triangles.size() < surface.triangles.size()) {
    const SurfaceLocator locator(near);
    std::vector<char> exact(queries.size(), 0);
    parallel_for(0, static_cast<std::int64_t>(queries.size()), 256, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t i = b; i < e; ++i) {
        hits[i] = locator.nearest(queries[i]);
        double room = 1e300;  // distance from the query to the inner box's faces
        for (int a = 0; a < 3; ++a) room = std::min({room, queries[i][a] - lo[a], hi[a] - queries[i][a]});
        exact[i] = hits[i].distance <= room;
      }
    });
    for (std::size_t i = 0; i < queries.size(); ++i)
      if (!exact[i]) redo.push_back(i);
  } else {
    for (std::size_t i = 0; i < queries.size(); ++i) redo.push_back(i);
  }
  if (redo.empty()) return hits;
  const SurfaceLocator whole(surface);
  parallel_for(0, static_cast<std::int64_t>(redo.size()), 256, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) hits[redo[i]] = whole.nearest(queries[redo[i]]);
  });
  return hits;
}

}  // namespace

std::vector<std::int64_t> select_nodes(const Mesh& mesh, const std::string& node_set, const std::string& nodes) {
  if (!node_set.empty()) {
    const auto it = mesh.node_sets.find(node_set);
    if (it == mesh.node_sets.end())
      throw Error("node_set '" + node_set + "' is not in the mesh; " + set_names(mesh),
                  "name one of its sets, label one first with mesh.label_nodes, or leave node_set empty for the "
                  "boundary nodes");
    std::vector<std::int64_t> out = it->second;
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  if (nodes == "all") {
    std::vector<std::int64_t> out(mesh.points.size());
    std::iota(out.begin(), out.end(), std::int64_t{0});
    return out;
  }
  auto out = boundary_nodes(mesh);
  if (out.empty() && !mesh.points.empty())
    throw Error("the mesh has no boundary nodes: it has no volume elements, triangles or quads",
                "use nodes: all to measure every node of a point cloud");
  return out;
}

Scalars distance_stats(std::vector<double> d, const std::vector<double>& s) {
  Scalars stats;
  const auto n = static_cast<double>(d.size());
  stats.set("count", n);
  if (d.empty()) {
    for (const char* name : {"mean", "median", "p95", "max", "sigma", "signed_mean"}) stats.set(name, kNaN, "mm");
    return stats;
  }
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / n;
  double var = 0;
  for (const double x : d) var += (x - mean) * (x - mean);
  std::sort(d.begin(), d.end());
  stats.set("mean", mean, "mm")
      .set("median", quantile(d, 0.5), "mm")
      .set("p95", quantile(d, 0.95), "mm")
      .set("max", d.back(), "mm")
      .set("sigma", std::sqrt(var / n), "mm")
      .set("signed_mean", std::accumulate(s.begin(), s.end(), 0.0) / n, "mm");
  return stats;
}

SurfaceDistanceOut surface_distance_run(const SurfaceDistanceIn& in, const SurfaceDistanceParams& p, const Context& ctx) {
  const Mesh& m = *in.mesh;
  auto chosen = select_nodes(m, p.node_set, p.nodes);
  std::size_t skipped = 0;
  if (in.within) {
    const auto outside = nodes_outside([&] {
      std::vector<std::array<double, 3>> x;
      x.reserve(chosen.size());
      for (const auto n : chosen) x.push_back(m.points[n]);
      return x;
    }(), in.within->grid);
    skipped = outside.size();
    std::vector<std::int64_t> kept;
    kept.reserve(chosen.size() - outside.size());
    for (std::size_t i = 0, o = 0; i < chosen.size(); ++i) {
      if (o < outside.size() && outside[o] == i) ++o;
      else kept.push_back(chosen[i]);
    }
    if (kept.empty() && !chosen.empty())
      throw Error("all " + std::to_string(chosen.size()) + " measured nodes are outside the 'within' image (" +
                      in.within->grid.describe() + ")",
                  "give the image the mesh lies in (a mesh in metres needs options: {scale: 1000} when read)");
    chosen = std::move(kept);
  }

  std::vector<std::array<double, 3>> queries;
  queries.reserve(chosen.size());
  for (const auto n : chosen) queries.push_back(m.points[n]);
  const auto hits = nearest_points(*in.surface, queries);
  std::vector<double> d(chosen.size()), s(chosen.size());
  for (std::size_t i = 0; i < hits.size(); ++i) d[i] = hits[i].distance, s[i] = hits[i].signed_distance;
  ctx.check_cancelled();

  auto out = std::make_shared<Mesh>(m);
  std::vector<double> unsigned_values(m.points.size(), kNaN), signed_values(m.points.size(), kNaN);
  for (std::size_t i = 0; i < chosen.size(); ++i) unsigned_values[chosen[i]] = d[i], signed_values[chosen[i]] = s[i];
  put_point_array(*out, p.array, std::move(unsigned_values));
  put_point_array(*out, p.array + "_signed", std::move(signed_values));

  auto stats = std::make_shared<Scalars>(distance_stats(std::move(d), s));
  stats->set("skipped", static_cast<double>(skipped));
  return {out, stats};
}

NodeType surface_distance_node() {
  return NodeSpec<SurfaceDistanceIn, SurfaceDistanceOut, SurfaceDistanceParams>("mesh.surface_distance", 2)
      .doc("Point-to-surface distance of mesh nodes (a node set, the boundary or all) to a triangle surface: exact "
           "nearest point on a triangle, signed by the pseudo-normal (outside positive; thesis eq. 5.2).")
      .input("mesh", &SurfaceDistanceIn::mesh, "mesh whose nodes are measured, world mm")
      .input("surface", &SurfaceDistanceIn::surface,
             "triangle surface, world mm (closed and outward for a meaningful sign, as image.isosurface gives)")
      .optional_input("within", &SurfaceDistanceIn::within,
                      "only nodes inside this image's extent are measured (e.g. skin nodes inside the patient image)")
      .output("mesh", &SurfaceDistanceOut::mesh,
              "the mesh with point data <array> (mm) and <array>_signed (outside positive); NaN where not measured")
      .output("stats", &SurfaceDistanceOut::stats,
              "count, mean, median, p95, max, sigma, signed_mean (mm) over the measured nodes, and skipped (outside "
              "'within')")
      .param("node_set", &SurfaceDistanceParams::node_set, "", any_value(),
             "node set to measure (e.g. skin); empty = the nodes chosen by 'nodes'")
      .choice("nodes", &SurfaceDistanceParams::nodes, {"boundary", "all"},
              "when node_set is empty: the boundary nodes of the volume elements, or every node")
      .param("array", &SurfaceDistanceParams::array, "", any_value(), "name of the point data array written")
      .check([](const SurfaceDistanceParams& p) -> std::pair<std::string, std::string> {
        if (!p.node_set.empty() && p.nodes != "boundary")
          return {"node_set and nodes: " + p.nodes + " both choose the nodes", "give one of them"};
        if (p.array.empty()) return {"array is empty", "name the point data array, e.g. skin_distance"};
        return {"", ""};
      })
      .run(&surface_distance_run);
}

}  // namespace mf::nodes::mesh
