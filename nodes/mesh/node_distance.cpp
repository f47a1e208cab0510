#include "nodes/mesh/node_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nodes/mesh/surface_distance.h"

namespace mf::nodes::mesh {

namespace {

void put_array(Mesh& m, DataArray a) {
  auto& pd = m.point_data;
  pd.erase(std::remove_if(pd.begin(), pd.end(), [&](const DataArray& d) { return d.name == a.name; }), pd.end());
  pd.push_back(std::move(a));
}

// Node i of one mesh must be node i of the other: same node count, and the same cells when both have any.
void require_same_nodes(const Mesh& m, const Mesh& ref) {
  const char* help = "give the reference made from the same mesh (mesh.warp, mesh.repair and mesh.deform_known keep "
                     "nodes and elements in order)";
  if (m.points.size() != ref.points.size())
    throw Error("the reference has " + std::to_string(ref.points.size()) + " nodes and the mesh " +
                    std::to_string(m.points.size()), help);
  if (m.cell_types != ref.cell_types || m.connectivity != ref.connectivity)
    throw Error("the reference's elements are not the mesh's (other types or other nodes)", help);
}

}  // namespace

NodeDistanceOut node_distance_run(const NodeDistanceIn& in, const NodeDistanceParams& p, const Context&) {
  const Mesh& m = *in.mesh;
  const Mesh& ref = *in.reference;
  require_same_nodes(m, ref);
  const auto chosen = select_nodes(m, p.node_set, p.nodes);
  const std::size_t n = m.points.size(), count = chosen.size();

  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  DataArray dist{p.array, 1, std::vector<double>(n, kNaN)};
  DataArray vec{p.array + "_vector", 3, std::vector<double>(3 * n, kNaN)};
  std::vector<double> d(count);
  for (std::size_t k = 0; k < count; ++k) {
    const auto i = static_cast<std::size_t>(chosen[k]);
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double e = m.points[i][a] - ref.points[i][a];
      vec.values[3 * i + a] = e;
      s += e * e;
    }
    d[k] = dist.values[i] = std::sqrt(s);
  }
  // distance_stats' signed_mean has no meaning here (a distance between two points has no side)
  const Scalars all = distance_stats(d, d);
  auto stats = std::make_shared<Scalars>();
  for (const auto& e : all.entries)
    if (e.name != "signed_mean") stats->entries.push_back(e);

  auto out = std::make_shared<Mesh>(m);
  put_array(*out, std::move(dist));
  put_array(*out, std::move(vec));
  return {out, stats};
}

NodeType node_distance_node() {
  return NodeSpec<NodeDistanceIn, NodeDistanceOut, NodeDistanceParams>("mesh.node_distance", 1)
      .doc("Distance from each node to the same node of a reference mesh of the same topology (e.g. a morphed mesh "
           "against the known truth): mean, median, p95, max, sigma, and the distances as point data.")
      .input("mesh", &NodeDistanceIn::mesh, "mesh whose nodes are measured, world mm")
      .input("reference", &NodeDistanceIn::reference,
             "mesh of the same node count, cell types and connectivity (the truth), world mm")
      .output("mesh", &NodeDistanceOut::mesh,
              "the mesh with point data <array> (mm) and <array>_vector (mesh - reference, mm); NaN where not measured")
      .output("stats", &NodeDistanceOut::stats, "count, mean, median, p95, max, sigma (mm) over the measured nodes")
      .param("node_set", &NodeDistanceParams::node_set, "", any_value(),
             "node set to measure; empty = the nodes chosen by 'nodes'")
      .choice("nodes", &NodeDistanceParams::nodes, {"all", "boundary"},
              "when node_set is empty: every node, or the boundary nodes of the volume elements")
      .param("array", &NodeDistanceParams::array, "", any_value(), "name of the point data array written")
      .check([](const NodeDistanceParams& p) -> std::pair<std::string, std::string> {
        if (!p.node_set.empty() && p.nodes != "all")
          return {"node_set and nodes: " + p.nodes + " both choose the nodes", "give one of them"};
        if (p.array.empty()) return {"array is empty", "name the point data array, e.g. node_error"};
        return {"", ""};
      })
      .run(&node_distance_run);
}

}  // namespace mf::nodes::mesh
