// mesh.label_nodes on a generated hex block, the boundary it relies on, and its sets in .inp/.feb/.vtu files.
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <filesystem>

#include "framework/registry.h"
#include "nodes/io/register_io.h"
#include "nodes/mesh/boundary.h"
#include "nodes/mesh/label_nodes.h"
#include "nodes/types/register_types.h"
#include "nodes/types/surface_measures.h"
#include "surface_fixtures.h"

using namespace mf;
using namespace mf::nodes::mesh;
using namespace mf::test;

namespace {

// A block of 4 x 3 x 2 hexahedra of 2.5 mm: 60 nodes, 6 of them interior (the middle layer z = 2.5).
std::shared_ptr<Mesh> block() { return hex_block({4, 3, 2}, 2.5); }

// A square in the plane z = `z`, larger than the block.
std::shared_ptr<Surface> plane(double z) {
  auto s = std::make_shared<Surface>();
  s->points = {{-5, -5, z}, {20, -5, z}, {20, 20, z}, {-5, 20, z}};
  s->triangles = {{0, 1, 2}, {0, 2, 3}};
  return s;
}

LabelNodesParams rule(std::string set, std::string rule_name) {
  LabelNodesParams p;
  p.set = std::move(set);
  p.rule = std::move(rule_name);
  return p;
}

std::vector<std::int64_t> layer(double z, const Mesh& m, bool boundary_only) {
  std::vector<std::int64_t> out;
  for (std::size_t n = 0; n < m.points.size(); ++n) {
    const auto& x = m.points[n];
    const bool interior = x[0] > 0 && x[0] < 10 && x[1] > 0 && x[1] < 7.5 && x[2] > 0 && x[2] < 5;
    if (std::abs(x[2] - z) < 1e-9 && !(boundary_only && interior)) out.push_back(static_cast<std::int64_t>(n));
  }
  return out;
}

struct TempFolder {
  std::filesystem::path path;
  TempFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "mf_test_label_XXXXXX").string();
    REQUIRE(mkdtemp(pattern.data()));
    path = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

TEST_CASE("the boundary of a hex block is its outer faces, outward, and their nodes", "[mesh][boundary]") {
  const auto m = block();
  const auto faces = boundary_faces(*m);
  CHECK(faces.size() == 2 * (4 * 3 + 4 * 2 + 3 * 2));
  CHECK(boundary_nodes(*m).size() == 60 - 6);
  const auto surface = boundary_surface(*m);
  CHECK(surface.surface.triangles.size() == 2 * faces.size());
  CHECK(open_edges(surface.surface) == 0);
  CHECK(enclosed_volume(surface.surface) == Approx(10.0 * 7.5 * 5.0));
  CHECK(surface.mesh_nodes == boundary_nodes(*m));
}

TEST_CASE("a wedge and a tetrahedron glued to a hexahedron share their faces with it", "[mesh][boundary]") {
  auto m = hex_block({1, 1, 1}, 1.0);
  // a wedge on the top face (nodes 4 5 6 7 at z = 1) and a tetrahedron on the x = 1 face (1 2 6 5)
  m->points.push_back({0.5, 0, 2});  // 8
  m->points.push_back({0.5, 1, 2});  // 9
  m->add_cell(CellType::Wedge, {4, 5, 8, 7, 6, 9});
  m->points.push_back({2, 0.5, 0.5});  // 10
  m->add_cell(CellType::Tetra, {1, 2, 5, 10});
  m->cell_data.clear();
  const auto faces = boundary_faces(*m);
  // hexahedron 6 - 1 (top) - 0 (the tet covers only half of the x = 1 quad, so no face matches) = 5,
  // wedge 5 - 1 = 4, tetrahedron 4
  CHECK(faces.size() == 5 + 4 + 4);
  const auto s = boundary_surface(*m).surface;
  // the tetrahedron overlaps the hexahedron's x = 1 face, so the surface is not closed there, but every
  // face is outward: the signed volume counts each element once
  CHECK(enclosed_volume(s) > 1.0);
}

TEST_CASE("rule boundary labels the boundary nodes", "[mesh][label_nodes]") {
  const auto out = label_nodes_run({block(), nullptr}, rule("outer", "boundary"), null_context());
  CHECK(out.mesh->node_sets.at("outer").size() == 54);
  CHECK(out.stats->get("nodes").value() == 54);
}

TEST_CASE("rule near_surface labels the boundary nodes, or all nodes, within distance_mm of the surface", "[mesh][label_nodes]") {
  const auto m = block();
  auto p = rule("skin", "near_surface");
  p.distance_mm = 0.5;
  const auto boundary = label_nodes_run({m, plane(2.8)}, p, null_context());
  CHECK(boundary.mesh->node_sets.at("skin") == layer(2.5, *m, true));
  CHECK(boundary.mesh->node_sets.at("skin").size() == 14);
  CHECK(boundary.stats->get("candidates").value() == 54);
  p.among = "all";
  CHECK(label_nodes_run({m, plane(2.8)}, p, null_context()).mesh->node_sets.at("skin").size() == 20);
  p.distance_mm = 0.2;  // the layer is 0.3 mm away
  CHECK(label_nodes_run({m, plane(2.8)}, p, null_context()).mesh->node_sets.at("skin").empty());
  CHECK_THROWS_WITH(label_nodes_run({m, nullptr}, rule("skin", "near_surface"), null_context()),
                    "rule near_surface needs the input 'surface'");
}

TEST_CASE("skin and bone sets from two surfaces, bone leaving out the skin nodes", "[mesh][label_nodes]") {
  const auto m = block();
  auto skin = rule("skin", "near_surface");
  skin.distance_mm = 2.0;
  const auto with_skin = label_nodes_run({m, plane(6.0)}, skin, null_context());  // the top layer, z = 5
  CHECK(with_skin.mesh->node_sets.at("skin") == layer(5.0, *m, true));
  auto bone = rule("bone", "near_surface");
  bone.distance_mm = 3.0;  // reaches z = 2.5 and z = 5 from z = 4.5... but skin is excluded
  bone.exclude = {"skin"};
  const auto with_both = label_nodes_run({with_skin.mesh, plane(4.5)}, bone, null_context());
  CHECK(with_both.mesh->node_sets.at("bone") == layer(2.5, *m, true));
  CHECK(with_both.stats->get("excluded").value() == 20);
  CHECK(with_both.mesh->node_sets.at("skin") == layer(5.0, *m, true));
  bone.exclude = {"teeth"};
  CHECK_THROWS_WITH(label_nodes_run({with_skin.mesh, plane(4.5)}, bone, null_context()),
                    "exclude names node set 'teeth', which is not in the mesh");
}

TEST_CASE("rules element_set and cell_value label the nodes of those elements", "[mesh][label_nodes]") {
  auto m = block();
  m->element_sets["corner"] = {0};
  auto by_set = rule("corner_nodes", "element_set");
  by_set.element_set = "corner";
  CHECK(label_nodes_run({m, nullptr}, by_set, null_context()).mesh->node_sets.at("corner_nodes") ==
        std::vector<std::int64_t>{0, 1, 5, 6, 20, 21, 25, 26});
  auto by_value = rule("upper", "cell_value");
  by_value.array = "material";
  by_value.value = 2;
  const auto upper = label_nodes_run({m, nullptr}, by_value, null_context()).mesh->node_sets.at("upper");
  auto expected = layer(2.5, *m, false);
  const auto top = layer(5.0, *m, false);
  expected.insert(expected.end(), top.begin(), top.end());
  CHECK(upper == expected);
  by_value.array = "density";
  CHECK_THROWS_WITH(label_nodes_run({m, nullptr}, by_value, null_context()),
                    "cell data array 'density' is not in the mesh; its cell arrays are 'material'");
  by_set.element_set = "lip";
  CHECK_THROWS_WITH(label_nodes_run({m, nullptr}, by_set, null_context()),
                    "element_set 'lip' is not in the mesh; its element sets are 'corner'");
}

TEST_CASE("the node type refuses an unnamed set and a rule without its argument when the graph loads", "[mesh][label_nodes]") {
  const NodeType type = label_nodes_node();
  const auto check = [&](const std::vector<std::pair<std::string, ParamValue>>& given) {
    std::vector<ParamValue> values;
    for (const auto& spec : type.params) {
      ParamValue v = spec.default_value;
      for (const auto& [name, value] : given)
        if (name == spec.name) v = value;
      values.push_back(v);
    }
    return type.check(values, {}).first;
  };
  CHECK(check({}) == "set is empty");
  CHECK(check({{"set", std::string("a")}, {"rule", std::string("cell_value")}}) == "rule cell_value needs array");
  CHECK(check({{"set", std::string("a")}, {"exclude", std::vector<std::string>{"a"}}}) ==
        "exclude names the set being made ('a')");
  CHECK(check({{"set", std::string("a")}}).empty());
}

TEST_CASE("labelled node sets survive the .inp, .feb and .vtu writers", "[mesh][label_nodes]") {
  static Registry registry;
  static const bool filled = [] {
    register_types(registry);
    register_io_formats(registry);
    return true;
  }();
  (void)filled;
  auto skin = rule("skin", "near_surface");
  skin.distance_mm = 2.0;
  auto bone = rule("bone", "near_surface");
  const auto with_skin = label_nodes_run({block(), plane(6.0)}, skin, null_context()).mesh;
  const auto labelled = label_nodes_run({with_skin, plane(-1.0)}, bone, null_context()).mesh;
  REQUIRE(labelled->node_sets.size() == 2);
  TempFolder folder;
  for (const char* name : {"face.inp", "face.feb", "face.vtu"}) {
    const auto path = folder.path / name;
    const FileWriter* writer = registry.writer_for("mesh", path);
    REQUIRE(writer);
    writer->write(*labelled, path);
    const auto back = std::dynamic_pointer_cast<const Mesh>(registry.reader_for("mesh", path)->read(path, {}));
    INFO(name);
    REQUIRE(back);
    CHECK(back->node_sets == labelled->node_sets);
  }
}
