// Tests of nodes/io/abaqus: keywords, continuation lines, sets, node order, round trips, errors.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

// sample_mesh() as Abaqus writes it, with ids 10, 20, ... and the wedge in Abaqus order.
const char* const kNodes =
    "*Node, nset=all_nodes\n"
    "  10, 0., 0., 0.\n  20, 1., 0., 0.\n  30, 1., 1., 0.\n  40, 0., 1., 0.\n"
    "  50, 0., 0., 1.\n  60, 1., 0., 1.\n  70, 1., 1., 1.\n  80, 0., 1., 1.\n"
    "** the roof ridge\n"
    "  90, 0.5, 0., 1.75\n 100, 0.5, 1., 1.75\n 110, 2., 0., 0.\n 120, 2., 0.5, 1.5E+00\n";

const char* const kModel =
    "*Element, type=C3D8R, elset=bricks\n"
    " 101, 10, 20, 30, 40,\n"
    "      50, 60, 70, 80\n"
    "*ELEMENT, TYPE=C3D6, ELSET=roof\n"
    " 202, 50, 90, 60, 80, 100, 70\n"
    "*Element, type=C3D4,\n"
    "   elset=tets\n"
    " 303, 20, 110, 30, 120\n"
    "*Nset, nset=base, generate\n"
    " 10, 40, 10\n"
    "*Elset, elset=everything\n"
    " BRICKS, roof, 303\n"
    "*Material, name=steel\n"
    "*Elastic\n"
    " 210000., 0.3\n"
    "*Step\n*Static\n*Boundary\n base, 1, 3\n*End Step\n";

std::vector<std::int64_t> cell_nodes(const Mesh& m, std::size_t c) {
  return {m.connectivity.begin() + m.offsets[c], m.connectivity.begin() + m.offsets[c + 1]};
}

}  // namespace

TEST_CASE("an Abaqus input is read with VTK node order, 0-based sets and any ids", "[io][abaqus]") {
  TempDir dir;
  write_text(dir / "m.inp", std::string("** a model\n*Heading\n test\n") + kNodes + kModel);
  auto m = read_mesh(dir / "m.inp");
  Mesh expected = sample_mesh();
  expected.node_sets = {{"all_nodes", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}}, {"base", {0, 1, 2, 3}}};
  expected.element_sets = {{"bricks", {0}}, {"roof", {1}}, {"tets", {2}}, {"everything", {0, 1, 2}}};
  check_same_mesh(*m, expected);
  CHECK(cell_nodes(*m, 1) == std::vector<std::int64_t>{4, 5, 8, 7, 6, 9});  // C3D6 reordered to VTK
  for (const auto& q : nodes::mesh::mesh_quality(*m)) CHECK(q.min_det > 0);
}

TEST_CASE("an Abaqus input can include another file", "[io][abaqus]") {
  TempDir dir;
  write_text(dir / "nodes.inc", kNodes);
  write_text(dir / "main.inp", std::string("*Heading\n*Include, input=nodes.inc\n") + kModel);
  auto m = read_mesh(dir / "main.inp");
  CHECK(m->points.size() == 12);
  CHECK(m->cell_count() == 3);
}

TEST_CASE("an Abaqus round trip keeps nodes, elements and sets", "[io][abaqus]") {
  TempDir dir;
  Mesh m = sample_mesh();
  m.node_sets["a set with spaces"] = {5, 6};
  CaptureLog err;
  write_mesh(m, dir / "s.inp", err);
  CHECK(err.text().empty());
  auto text = read_text(dir / "s.inp");
  CHECK_THAT(text, Contains("*ELEMENT, TYPE=C3D6\n2, 5, 9, 6, 8, 10, 7\n"));  // Abaqus wedge order, 1-based
  CHECK_THAT(text, Contains("*NSET, NSET=\"a set with spaces\"\n6, 7\n"));
  auto back = read_mesh(dir / "s.inp");
  check_same_mesh(*back, m, 1e-15);
  CHECK(dir.files() == std::vector<std::string>{"s.inp"});
}

TEST_CASE("Abaqus reading errors name the file and line", "[io][abaqus][errors]") {
  TempDir dir;
  auto error_for = [&](const std::string& text) {
    write_text(dir / "e.inp", text);
    return mesh_error(dir / "e.inp");
  };
  const std::string where = (dir / "e.inp").string();
  const std::string cube = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n5, 0, 0, 1\n6, 1, 0, 1\n7, 1, 1, 1\n8, 0, 1, 1\n";
  CHECK(error_for(cube + "*Element, type=S4R\n1, 1, 2, 3, 4\n") == where + ":10: unknown element type 'S4R'");
  CHECK(error_for(cube + "*Element, type=C3D20R\n") == where + ":10: unknown element type 'C3D20R'");
  CHECK(error_for(cube + "*Element, type=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 999\n") ==
        where + ":11: the element refers to node 999, which is not defined");
  CHECK(error_for("*Node\n1, 0, 0, 0\n2, 0., abc, 0.\n") == where + ":3: cannot read the node line '2, 0., abc, 0.'");
  CHECK(error_for("*Node\n1, 0, 0, 0\n1, 1, 0, 0\n") == where + ":3: node 1 is defined twice");
  CHECK(error_for(cube + "*Element, type=C3D8\n5, 1, 2, 3, 4, 5, 6, 7, 8, 1\n") ==
        where + ":11: element 5 has 9 node ids, a C3D8 has 8");
  CHECK(error_for(cube + "*Element, type=C3D8\n5, 1, 2, 3,\n 4, 5, 6, 7\n*Nset, nset=x\n1\n") ==
        where + ":11: element 5 has only 7 of its 8 node ids");
  CHECK(error_for(cube + "*Element, type=C3D8\n5, 1, 2, x, 4, 5, 6, 7, 8\n") ==
        where + ":11: cannot read the element line '5, 1, 2, x, 4, 5, 6, 7, 8'");
  CHECK(error_for(cube + "*Nset, nset=fixed\n1, 2,\n999\n") == where + ":12: node set 'fixed' refers to node 999, which is not defined");
  CHECK(error_for(cube + "*Nset, nset=fixed\n1, bottom\n") ==
        where + ":11: 'bottom' in *NSET fixed is neither an id nor a defined node set");
  CHECK(error_for(cube + "*Elset, elset=e, generate\n1, 5, 0\n") == where + ":11: cannot read the GENERATE line '1, 5, 0'");
  CHECK(error_for(cube + "*Element\n") == where + ":10: *ELEMENT needs a TYPE= parameter");
  CHECK(error_for("*Part, name=p\n*End Part\n*Assembly, name=a\n*Instance, name=i, part=p\n 10., 0., 0.\n*End Instance\n") ==
        where + ":5: the instance is translated or rotated, which morphflow does not apply");
  CHECK(mesh_error(dir / "none.inp") == "cannot open '" + (dir / "none.inp").string() + "': no such file");
}

TEST_CASE("a mirrored Abaqus wedge is warned about and kept as it is", "[io][abaqus]") {
  TempDir dir;
  // The VTK wedge order written as if it were Abaqus order: every corner Jacobian is negative.
  write_text(dir / "w.inp", std::string(kNodes) + "*Element, type=C3D6\n1, 50, 60, 90, 80, 70, 100\n");
  CaptureLog err;
  auto m = read_mesh(dir / "w.inp", {}, err);
  CHECK_THAT(err.text(), Contains("1 of 1 elements are inverted or degenerate"));
  CHECK(cell_nodes(*m, 0) == std::vector<std::int64_t>{4, 8, 5, 7, 9, 6});
}

TEST_CASE("an Abaqus file that does not start with a keyword is refused as not a valid file", "[io][abaqus][errors]") {
  TempDir dir;
  write_text(dir / "a.inp", "** exported\nhello world\n*Node\n1, 0, 0, 0\n");
  CHECK(mesh_error(dir / "a.inp") ==
        (dir / "a.inp").string() + ":2: not a valid Abaqus .inp file: the line 'hello world' comes before any *keyword line");
  write_text(dir / "b.inp", "*Heading\n\x89PNG\r\n\x1a\n");  // a PNG signature
  CHECK(mesh_error(dir / "b.inp") == (dir / "b.inp").string() + ":3: not a valid Abaqus .inp file: byte 0x1a in column 1 is not text");
}

TEST_CASE("Abaqus GENERATE ranges and set names cost nothing until checked against the defined ids", "[io][abaqus]") {
  TempDir dir;
  const std::string cube = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n5, 0, 0, 1\n6, 1, 0, 1\n7, 1, 1, 1\n8, 0, 1, 1\n"
                           "*Element, type=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n";
  const std::string where = (dir / "g.inp").string();
  // Each GENERATE id was stored: 2^40 of them filled memory; a range ending at the largest id never ended.
  write_text(dir / "g.inp", cube + "*Nset, nset=all, generate\n1, 1099511627776\n");
  CHECK(mesh_error(dir / "g.inp") == where + ":13: node set 'all' refers to node 9, which is not defined");
  write_text(dir / "g.inp", cube + "*Nset, nset=top, generate\n9223372036854775806, 9223372036854775807\n");
  CHECK(mesh_error(dir / "g.inp") == where + ":13: node set 'top' refers to node 9223372036854775806, which is not defined");
  // Naming a set 100 times in the next, five levels deep, made 8 x 10^10 entries.
  std::string sets = "*Nset, nset=s0, generate\n1, 8\n";
  for (int level = 1; level <= 5; ++level) {
    sets += "*Nset, nset=s" + std::to_string(level) + "\n";
    for (int i = 0; i < 100; ++i) sets += "s" + std::to_string(level - 1) + (i % 10 == 9 ? "\n" : ", ");
  }
  write_text(dir / "g.inp", cube + sets);
  auto m = read_mesh(dir / "g.inp");
  CHECK(m->node_sets.at("s5") == std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
}

TEST_CASE("an Abaqus *INCLUDE loop is refused instead of recursing for ever", "[io][abaqus][errors]") {
  TempDir dir;
  write_text(dir / "a.inp", "*Heading\n*Include, input=b.inc\n");
  write_text(dir / "b.inc", "*Node\n1, 0, 0, 0\n*Include, input=a.inp\n");
  CHECK(mesh_error(dir / "a.inp") == (dir / "b.inc").string() + ":3: *INCLUDE of '" + (dir / "a.inp").string() +
                                         "', which is already being read (the includes form a loop)");
}
