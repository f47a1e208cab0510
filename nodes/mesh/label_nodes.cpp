#include "nodes/mesh/label_nodes.h"

#include <algorithm>
#include <cmath>

#include "nodes/mesh/boundary.h"
#include "nodes/mesh/surface_distance.h"
#include "nodes/mesh/surface_locator.h"

namespace mf::nodes::mesh {

namespace {

using Nodes = std::vector<std::int64_t>;

Nodes near_surface(const Mesh& m, const Surface& surface, const Nodes& candidates, double distance_mm) {
  const SurfaceLocator locator(surface);
  std::vector<char> near(candidates.size(), 0);
  parallel_for(0, static_cast<std::int64_t>(candidates.size()), 256, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t i = lo; i < hi; ++i) near[i] = locator.nearest(m.points[candidates[i]]).distance <= distance_mm;
  });
  Nodes out;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (near[i]) out.push_back(candidates[i]);
  return out;
}

// The distinct nodes of the listed cells, sorted.
Nodes nodes_of_cells(const Mesh& m, const std::vector<std::int64_t>& cells) {
  Nodes out;
  for (const auto c : cells) out.insert(out.end(), m.connectivity.begin() + m.offsets[c], m.connectivity.begin() + m.offsets[c + 1]);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Nodes of_element_set(const Mesh& m, const std::string& name) {
  const auto it = m.element_sets.find(name);
  if (it == m.element_sets.end()) {
    std::string names;
    for (const auto& [n, cells] : m.element_sets) names += " '" + n + "'";
    throw Error("element_set '" + name + "' is not in the mesh; " +
                    (names.empty() ? std::string("it has no element sets") : "its element sets are" + names),
                "name one of its element sets, or use rule: cell_value with a cell data array");
  }
  return nodes_of_cells(m, it->second);
}

Nodes of_cell_value(const Mesh& m, const std::string& array, double value) {
  const auto it = std::find_if(m.cell_data.begin(), m.cell_data.end(), [&](const auto& a) { return a.name == array; });
  if (it == m.cell_data.end()) {
    std::string names;
    for (const auto& a : m.cell_data) names += " '" + a.name + "'";
    throw Error("cell data array '" + array + "' is not in the mesh; " +
                    (names.empty() ? std::string("it has no cell data") : "its cell arrays are" + names),
                "name one of its cell arrays (e.g. an ANSYS attribute column read as ansys_*)");
  }
  if (it->components != 1)
    throw Error("cell data array '" + array + "' has " + std::to_string(it->components) + " components",
                "give a one-component attribute array");
  // Attribute values are ids stored as doubles: equal up to rounding of their text form.
  const double tolerance = 1e-9 * std::max(1.0, std::abs(value));
  std::vector<std::int64_t> cells;
  for (std::size_t c = 0; c < m.cell_count(); ++c)
    if (std::abs(it->values[c] - value) <= tolerance) cells.push_back(static_cast<std::int64_t>(c));
  return nodes_of_cells(m, cells);
}

}  // namespace

LabelNodesOut label_nodes_run(const LabelNodesIn& in, const LabelNodesParams& p, const Context& ctx) {
  const Mesh& m = *in.mesh;
  Nodes chosen, candidates;
  if (p.rule == "boundary") {
    chosen = select_nodes(m, "", "boundary");
  } else if (p.rule == "near_surface") {
    if (!in.surface)
      throw Error("rule near_surface needs the input 'surface'", "connect a surface, e.g. an image.isosurface's output");
    candidates = select_nodes(m, "", p.among);
    chosen = near_surface(m, *in.surface, candidates, p.distance_mm);
  } else if (p.rule == "element_set") {
    chosen = of_element_set(m, p.element_set);
  } else {
    chosen = of_cell_value(m, p.array, p.value);
  }
  std::size_t excluded = 0;
  for (const auto& name : p.exclude) {
    const auto it = m.node_sets.find(name);
    if (it == m.node_sets.end())
      throw Error("exclude names node set '" + name + "', which is not in the mesh",
                  "label that set first (an upstream mesh.label_nodes), or drop it from exclude");
    Nodes other = it->second;
    std::sort(other.begin(), other.end());
    const auto before = chosen.size();
    std::erase_if(chosen, [&](std::int64_t n) { return std::binary_search(other.begin(), other.end(), n); });
    excluded += before - chosen.size();
  }
  if (chosen.empty())
    ctx.log("warning: mesh.label_nodes: node set '" + p.set + "' is empty (rule " + p.rule + ")");

  auto out = std::make_shared<Mesh>(m);
  if (out->node_sets.count(p.set)) ctx.log("mesh.label_nodes: replaces the mesh's node set '" + p.set + "'");
  const auto count = chosen.size();
  out->node_sets[p.set] = std::move(chosen);
  auto stats = std::make_shared<Scalars>();
  stats->set("nodes", static_cast<double>(count)).set("excluded", static_cast<double>(excluded));
  if (p.rule == "near_surface") stats->set("candidates", static_cast<double>(candidates.size()));
  return {out, stats};
}

NodeType label_nodes_node() {
  return NodeSpec<LabelNodesIn, LabelNodesOut, LabelNodesParams>("mesh.label_nodes", 1)
      .doc("Adds a named node set chosen by one rule: the boundary, boundary nodes near a surface (e.g. skin "
           "within 2 mm of the skin isosurface), or the nodes of an element set or cell attribute value; sets "
           "are written to .vtu, .inp and .feb.")
      .input("mesh", &LabelNodesIn::mesh, "mesh to label, world mm")
      .optional_input("surface", &LabelNodesIn::surface, "rule near_surface: the surface, world mm")
      .output("mesh", &LabelNodesOut::mesh, "the mesh with the node set added (or replaced)")
      .output("stats", &LabelNodesOut::stats, "nodes (in the set), excluded, candidates (near_surface: nodes tested)")
      .param("set", &LabelNodesParams::set, "", any_value(), "name of the node set, e.g. skin")
      .choice("rule", &LabelNodesParams::rule, {"boundary", "near_surface", "element_set", "cell_value"},
              "boundary: nodes on faces of one volume element; near_surface: nodes within distance_mm of the "
              "surface; element_set, cell_value: nodes of those elements")
      .param("distance_mm", &LabelNodesParams::distance_mm, "mm", at_least(0.0),
             "near_surface: largest point-to-surface distance")
      .choice("among", &LabelNodesParams::among, {"boundary", "all"}, "near_surface: the nodes tested")
      .param("element_set", &LabelNodesParams::element_set, "", any_value(), "element_set: the element set's name")
      .param("array", &LabelNodesParams::array, "", any_value(), "cell_value: the one-component cell data array")
      .param("value", &LabelNodesParams::value, "", any_value(), "cell_value: the attribute value (e.g. a material id)")
      .param("exclude", &LabelNodesParams::exclude, "", any_value(),
             "node sets whose nodes are left out (e.g. bone: exclude [skin] where the tissue is thin)")
      .check([](const LabelNodesParams& p) -> std::pair<std::string, std::string> {
        if (p.set.empty()) return {"set is empty", "name the node set, e.g. set: skin"};
        if (p.rule == "element_set" && p.element_set.empty())
          return {"rule element_set needs element_set", "name the element set whose nodes make the set"};
        if (p.rule == "cell_value" && p.array.empty())
          return {"rule cell_value needs array", "name the cell data array, e.g. array: ansys_material"};
        if (std::find(p.exclude.begin(), p.exclude.end(), p.set) != p.exclude.end())
          return {"exclude names the set being made ('" + p.set + "')", "exclude other sets only"};
        return {"", ""};
      })
      .run(&label_nodes_run);
}

}  // namespace mf::nodes::mesh
