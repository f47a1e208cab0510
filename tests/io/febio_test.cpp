// Tests of nodes/io/febio: FEBio 4.0 and 2.5 layouts, penta6 order, sets, round trips, errors.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

const char* const kNodes =
    "    <Nodes name=\"all\">\n"
    "      <node id=\"1\">0,0,0</node><node id=\"2\">1,0,0</node><node id=\"3\">1,1,0</node><node id=\"4\">0,1,0</node>\n"
    "      <node id=\"5\">0,0,1</node><node id=\"6\">1,0,1</node><node id=\"7\">1,1,1</node><node id=\"8\">0,1,1</node>\n"
    "      <node id=\"9\"> 0.5, 0, 1.75 </node><node id=\"10\">0.5,1,1.75</node>\n"
    "      <node id=\"11\">2,0,0</node><node id=\"12\">2,0.5,1.5e0</node>\n"
    "    </Nodes>\n";

// FEBio 4.0: sample_mesh() with the penta6 in FEBio (Abaqus-like) order and list-style sets.
const std::string kFeb4 = std::string("<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<febio_spec version=\"4.0\">\n"
                                      "  <Module type=\"solid\"/>\n  <Mesh>\n") +
                          kNodes +
                          "    <Elements type=\"hex8\" name=\"brick\">\n      <elem id=\"1\">1,2,3,4,5,6,7,8</elem>\n    </Elements>\n"
                          "    <Elements type=\"penta6\" name=\"roof\">\n      <elem id=\"2\">5,9,6,8,10,7</elem>\n    </Elements>\n"
                          "    <Elements type=\"tet4\" name=\"tip\">\n      <elem id=\"3\">2,11,3,12</elem>\n    </Elements>\n"
                          "    <NodeSet name=\"base\">1, 2, 3, 4</NodeSet>\n"
                          "    <ElementSet name=\"solid\">1,3</ElementSet>\n"
                          "  </Mesh>\n  <MeshDomains><SolidDomain name=\"brick\" mat=\"m\"/></MeshDomains>\n</febio_spec>\n";

std::vector<std::int64_t> cell_nodes(const Mesh& m, std::size_t c) {
  return {m.connectivity.begin() + m.offsets[c], m.connectivity.begin() + m.offsets[c + 1]};
}

}  // namespace

TEST_CASE("an FEBio 4.0 mesh is read with VTK node order, parts as element sets and list sets", "[io][febio]") {
  TempDir dir;
  write_text(dir / "m.feb", kFeb4);
  auto m = read_mesh(dir / "m.feb");
  Mesh expected = sample_mesh();
  expected.node_sets = {{"base", {0, 1, 2, 3}}};
  expected.element_sets = {{"brick", {0}}, {"roof", {1}}, {"tip", {2}}, {"solid", {0, 2}}};
  check_same_mesh(*m, expected);
  CHECK(cell_nodes(*m, 1) == std::vector<std::int64_t>{4, 5, 8, 7, 6, 9});  // penta6 reordered to VTK
  for (const auto& q : nodes::mesh::mesh_quality(*m)) CHECK(q.min_det > 0);
}

TEST_CASE("an FEBio 2.5 geometry with child-style sets is read", "[io][febio]") {
  TempDir dir;
  write_text(dir / "old.feb", std::string("<?xml version=\"1.0\"?>\n<febio_spec version=\"2.5\">\n<Geometry>\n") + kNodes +
                                  "<Elements type=\"hex8\" mat=\"1\" elset=\"Part1\">\n<elem id=\"7\">1,2,3,4,5,6,7,8</elem>\n</Elements>\n"
                                  "<NodeSet name=\"top\"><node id=\"5\"/><node id=\"8\"/><node id=\"6\"/></NodeSet>\n"
                                  "<ElementSet name=\"all\"><elem id=\"7\"/></ElementSet>\n</Geometry>\n</febio_spec>\n");
  auto m = read_mesh(dir / "old.feb");
  CHECK(m->cell_count() == 1);
  CHECK(m->node_sets.at("top") == std::vector<std::int64_t>{4, 5, 7});
  CHECK(m->element_sets.at("all") == std::vector<std::int64_t>{0});
  CHECK(m->element_sets.at("Part1") == std::vector<std::int64_t>{0});
}

TEST_CASE("an FEBio round trip keeps nodes, elements and sets", "[io][febio]") {
  TempDir dir;
  Mesh m = sample_mesh();
  m.element_sets["roof"] = {1};  // the wedge run: becomes the name of its <Elements> block
  write_mesh(m, dir / "s.feb");
  auto text = read_text(dir / "s.feb");
  CHECK_THAT(text, Contains("<Elements type=\"penta6\" name=\"roof\">\n\t\t\t<elem id=\"2\">5,9,6,8,10,7</elem>"));
  CHECK_THAT(text, Contains("<Elements type=\"hex8\" name=\"part1\">"));
  auto back = read_mesh(dir / "s.feb");
  Mesh expected = m;
  expected.element_sets["part1"] = {0};  // unnamed runs come back as parts
  expected.element_sets["part3"] = {2};
  check_same_mesh(*back, expected, 1e-15);
  // Written again, the parts name their blocks and nothing more is added.
  write_mesh(*back, dir / "t.feb");
  check_same_mesh(*read_mesh(dir / "t.feb"), expected, 1e-15);
}

TEST_CASE("FEBio reading errors name the file and line", "[io][febio][errors]") {
  TempDir dir;
  auto error_for = [&](const std::string& mesh_section) {
    write_text(dir / "e.feb", "<febio_spec version=\"4.0\">\n<Mesh>\n" + mesh_section + "</Mesh>\n</febio_spec>\n");
    return mesh_error(dir / "e.feb");
  };
  const std::string where = (dir / "e.feb").string();
  const std::string nodes = "<Nodes>\n<node id=\"1\">0,0,0</node>\n<node id=\"2\">1,0,0</node>\n</Nodes>\n";
  CHECK(error_for(nodes + "<Elements type=\"tet10\">\n<elem id=\"1\">1,2,3</elem>\n</Elements>\n") ==
        where + ":7: unknown element type 'tet10'");
  CHECK(error_for(nodes + "<Elements type=\"tet4\">\n<elem id=\"1\">1,2,3,4</elem>\n</Elements>\n") ==
        where + ":8: the element refers to node 3, which is not defined");
  CHECK(error_for(nodes + "<Elements type=\"tet4\">\n<elem id=\"1\">1,2,3</elem>\n</Elements>\n") ==
        where + ":8: element 1 has 3 nodes, a tet4 has 4");
  CHECK(error_for("<Nodes>\n<node id=\"1\">0,zero,0</node>\n</Nodes>\n") ==
        where + ":4: cannot read the coordinates '0,zero,0' of node 1");
  CHECK(error_for("<Nodes>\n<node>0,0,0</node>\n</Nodes>\n") == where + ":4: <node> needs an integer id attribute");
  CHECK(error_for(nodes + "<NodeSet name=\"n\">1,7</NodeSet>\n") == where + ":7: node set 'n' refers to node 7, which is not defined");
  CHECK(error_for(nodes + "<NodeSet name=\"n\">1,x</NodeSet>\n") == where + ":7: cannot read the id 'x' in <NodeSet name=\"n\">");
  CHECK(error_for("<Nodes>\n<node id=\"1\">0,0,0</node>\n</Mesh>\n") == where + ":5: not a valid FEBio .feb file: malformed XML: mismatched tag");
  write_text(dir / "x.feb", "<mesh/>\n");
  CHECK(mesh_error(dir / "x.feb") == "'" + (dir / "x.feb").string() + "' is not an FEBio file (its root element is <mesh>)");
  write_text(dir / "y.feb", "<febio_spec version=\"4.0\"><Material/></febio_spec>\n");
  CHECK(mesh_error(dir / "y.feb") == "'" + (dir / "y.feb").string() + "' has no <Mesh> or <Geometry> section");
}

TEST_CASE("an FEBio file nested a million levels deep outside the mesh still reads", "[io][febio]") {
  // The whole XML tree was kept, and freeing it recursed once per level until the stack overflowed.
  TempDir dir;
  const std::size_t depth = 1000000;
  std::string deep;
  deep.reserve(7 * depth + 100);
  for (std::size_t i = 0; i < depth; ++i) deep += "<a>";
  for (std::size_t i = 0; i < depth; ++i) deep += "</a>";
  std::string text = kFeb4;
  text.insert(text.find("</febio_spec>"), "<Output>" + deep + "</Output>\n");
  write_text(dir / "deep.feb", text);
  CHECK(read_mesh(dir / "deep.feb")->cell_count() == 3);
}
