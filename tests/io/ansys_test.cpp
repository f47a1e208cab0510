// Tests of nodes/io/ansys and nodes/io/element_order: the shared meshes, collapsed elements, errors.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"
#include "nodes/io/element_order.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

const char* const kCubeNodes =
    "       1 0.0000000000000E+00 0.0000000000000E+00 0.0000000000000E+00\n"
    "       2 0.1000000000000E+01 0.0000000000000E+00 0.0000000000000E+00\n"
    "       3 0.1000000000000E+01 0.1000000000000E+01 0.0000000000000E+00\n"
    "       4 0.0000000000000E+00 0.1000000000000E+01 0.0000000000000E+00\n"
    "       5 0.0000000000000E+00 0.0000000000000E+00 0.1000000000000E+01\n"
    "       6 0.1000000000000E+01 0.0000000000000E+00 0.1000000000000E+01\n"
    "       7 0.1000000000000E+01 0.1000000000000E+01 0.1000000000000E+01\n"
    "       8 0.0000000000000E+00 0.1000000000000E+01 0.1000000000000E+01\n";

std::string elem_line(std::array<int, 8> ids, int number) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%6d%6d%6d%6d%6d%6d%6d%6d     1     1     1     1     0%6d\n", ids[0], ids[1], ids[2], ids[3],
                ids[4], ids[5], ids[6], ids[7], number);
  return buf;
}

std::vector<std::int64_t> cell_nodes(const Mesh& m, std::size_t c) {
  return {m.connectivity.begin() + m.offsets[c], m.connectivity.begin() + m.offsets[c + 1]};
}

void check_all_positive(const Mesh& m) {
  auto quality = nodes::mesh::mesh_quality(m);
  std::size_t bad = 0;
  for (const auto& q : quality) bad += (q.min_det > 0 && q.volume > 0) ? 0 : 1;
  CHECK(bad == 0);
  std::size_t shared = 0;
  CHECK(orientation_conflicts(m, shared) == 0);
  CHECK(shared > 0);
}

}  // namespace

TEST_CASE("the shared face mesh reads as 8720 nodes, 6024 hexahedra and 318 positive wedges", "[io][ansys][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  auto face = read_mesh(shared_data() / "mesh" / "face.node");
  auto counts = type_counts(*face);
  std::cout << "face.node/.elem: " << face->points.size() << " nodes, " << counts[CellType::Hexahedron] << " hexahedra, "
            << counts[CellType::Wedge] << " wedges\n";
  CHECK(face->points.size() == 8720);
  CHECK(counts[CellType::Hexahedron] == 6024);
  CHECK(counts[CellType::Wedge] == 318);
  CHECK(face->cell_count() == 6342);
  check_all_positive(*face);
  // The attribute columns: MAT TYPE REAL SECNUM ESYS IEL.
  REQUIRE(face->cell_data.size() == 6);
  CHECK(face->cell_data[0].name == "ansys_mat");
  CHECK(face->cell_data[5].name == "ansys_id");
  CHECK(face->cell_data[5].values[3012] == 3013);
  // Line 3013 of face.elem is "3751 3664 3671 3671 38 188 130 130": I J K K M N O O -> (I,K,J, M,O,N).
  CHECK(cell_nodes(*face, 3012) == std::vector<std::int64_t>{3750, 3670, 3663, 37, 129, 187});
  // Line 2 of face.node: "2 0.5746867100000E-01-0.4089145000000E-02 0.8836310650000E-01" (numbers touch).
  CHECK(face->points[1][0] == Approx(0.057468671));
  CHECK(face->points[1][1] == Approx(-0.004089145));
  CHECK(face->points[1][2] == Approx(0.0883631065));
}

TEST_CASE("the shared tongue mesh reads as 946 nodes and 740 positive hexahedra", "[io][ansys][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  auto tongue = read_mesh(shared_data() / "mesh" / "tongue.elem");  // either half names the mesh
  auto counts = type_counts(*tongue);
  std::cout << "tongue.node/.elem: " << tongue->points.size() << " nodes, " << counts[CellType::Hexahedron] << " hexahedra, "
            << counts[CellType::Wedge] << " wedges\n";
  CHECK(tongue->points.size() == 946);
  CHECK(counts[CellType::Hexahedron] == 740);
  CHECK(tongue->cell_count() == 740);
  check_all_positive(*tongue);
}

TEST_CASE("the face mesh agrees with the reference conversion face_reference.vtu", "[io][ansys][vtu][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  auto face = read_mesh(shared_data() / "mesh" / "face.node");
  auto reference = read_mesh(shared_data() / "mesh" / "face_reference.vtu");
  REQUIRE(reference->points.size() == face->points.size());
  for (std::size_t i = 0; i < face->points.size(); ++i)
    for (int k = 0; k < 3; ++k) REQUIRE(reference->points[i][k] == Approx(face->points[i][k]).epsilon(1e-12));
  // meshio groups cells by type (all hexahedra, then all wedges), keeping their order within a type.
  std::map<CellType, std::vector<std::size_t>> ours_by_type, theirs_by_type;
  for (std::size_t c = 0; c < face->cell_count(); ++c) ours_by_type[face->cell_types[c]].push_back(c);
  for (std::size_t c = 0; c < reference->cell_count(); ++c) theirs_by_type[reference->cell_types[c]].push_back(c);
  REQUIRE(ours_by_type[CellType::Hexahedron].size() == theirs_by_type[CellType::Hexahedron].size());
  REQUIRE(ours_by_type[CellType::Wedge].size() == theirs_by_type[CellType::Wedge].size());
  std::size_t hex_mismatches = 0, wedge_set_mismatches = 0, same_order = 0;
  const std::size_t wedges = ours_by_type[CellType::Wedge].size();
  for (std::size_t i = 0; i < ours_by_type[CellType::Hexahedron].size(); ++i)
    hex_mismatches += cell_nodes(*face, ours_by_type[CellType::Hexahedron][i]) !=
                      cell_nodes(*reference, theirs_by_type[CellType::Hexahedron][i]);
  for (std::size_t i = 0; i < wedges; ++i) {
    auto ours = cell_nodes(*face, ours_by_type[CellType::Wedge][i]);
    auto theirs = cell_nodes(*reference, theirs_by_type[CellType::Wedge][i]);
    same_order += ours == theirs ? 1 : 0;
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    wedge_set_mismatches += ours != theirs;
  }
  CHECK(hex_mismatches == 0);
  CHECK(wedge_set_mismatches == 0);
  std::size_t shared = 0;
  const auto conflicts = orientation_conflicts(*reference, shared);
  std::cout << "face_reference.vtu: " << same_order << " of " << wedges << " wedges in our node order; " << conflicts
            << " faces shared with the same orientation\n";
}

TEST_CASE("units and scale turn the shared metre meshes into millimetres", "[io][ansys][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  auto metres = read_mesh(shared_data() / "mesh" / "tongue.node");
  auto mm = read_mesh(shared_data() / "mesh" / "tongue.node", {{"units", "m"}});
  auto scaled = read_mesh(shared_data() / "mesh" / "tongue.node", {{"scale", "1000"}});
  for (std::size_t i : {0, 100, 945})
    for (int k = 0; k < 3; ++k) {
      CHECK(mm->points[i][k] == Approx(1000 * metres->points[i][k]));
      CHECK(scaled->points[i][k] == mm->points[i][k]);
    }
  CHECK(mm->points[0][0] == Approx(113.6));  // tongue.node line 1: "1 0.1136 -0.023972 0.087835"
}

TEST_CASE("collapsed hexahedra become VTK wedges and tetrahedra with their orientation kept", "[io][ansys]") {
  using nodes::io::from_degenerate_hex;
  // I J K K M N O O -> (I,K,J, M,O,N)
  auto wedge = from_degenerate_hex({10, 11, 12, 12, 13, 14, 15, 15});
  CHECK(wedge.type == CellType::Wedge);
  CHECK(wedge.nodes == std::vector<std::int64_t>{10, 12, 11, 13, 15, 14});
  // I J K K M M M M -> (I,J,K,M)
  auto tet = from_degenerate_hex({1, 2, 3, 3, 4, 4, 4, 4});
  CHECK(tet.type == CellType::Tetra);
  CHECK(tet.nodes == std::vector<std::int64_t>{1, 2, 3, 4});
  // Another collapse: J = K and N = O; the wedge's triangles are (I,J,L) and (M,N,P).
  auto other = from_degenerate_hex({0, 1, 1, 3, 4, 5, 5, 7});
  CHECK(other.type == CellType::Wedge);
  REQUIRE(other.nodes.size() == 6);
  std::map<std::int64_t, std::int64_t> above = {{0, 4}, {1, 5}, {3, 7}};
  for (int k = 0; k < 3; ++k) CHECK(above[other.nodes[k]] == other.nodes[k + 3]);
  const std::vector<nodes::mesh::Point3> p = {{0, 0, 0}, {1, 0.5, 0}, {1, 0.5, 0}, {0, 1, 0},
                                              {0, 0, 1}, {1, 0.5, 1}, {1, 0.5, 1}, {0, 1, 1}};
  std::vector<nodes::mesh::Point3> corners;
  for (auto n : other.nodes) corners.push_back(p[n]);
  CHECK(nodes::mesh::element_quality(CellType::Wedge, corners).min_det > 0);
  CHECK_THAT(from_degenerate_hex({1, 2, 3, 4, 5, 5, 5, 5}).problem, Contains("pyramid"));
  CHECK_THAT(from_degenerate_hex({1, 2, 1, 2, 5, 6, 7, 8}).problem, Contains("neither a wedge"));
  CHECK(from_degenerate_hex({1, 2, 3, 4, 5, 6, 7, 8}).type == CellType::Hexahedron);
}

TEST_CASE("an ANSYS round trip keeps nodes, element order, types and attributes", "[io][ansys]") {
  TempDir dir;
  Mesh m = sample_mesh();
  m.node_sets.clear();
  m.element_sets.clear();
  m.cell_data.push_back({"ansys_mat", 1, {3, 4, 5}});
  write_mesh(m, dir / "s.node");
  CHECK(dir.files() == std::vector<std::string>{"s.elem", "s.node"});
  auto back = read_mesh(dir / "s.node");
  check_same_mesh(*back, m);
  REQUIRE(back->cell_data.size() == 6);
  CHECK(back->cell_data[0].values == std::vector<double>{3, 4, 5});
  CHECK(back->cell_data[5].values == std::vector<double>{1, 2, 3});  // ansys_id: the element numbers
  // The wedge {4,5,8,7,6,9} is written collapsed as I J K K M N O O = 5 9 6 6 8 10 7 7 (1-based).
  auto elem = read_text(dir / "s.elem");
  CHECK_THAT(elem, Contains("     5     9     6     6     8    10     7     7     4     1     1     1     0     2\n"));
  CHECK_THAT(read_text(dir / "s.node"), Contains("      12 2.0000000000000E+00 5.0000000000000E-01 1.5000000000000E+00\n"));
}

TEST_CASE("writing sets and data to an ANSYS mesh warns that they are dropped", "[io][ansys]") {
  TempDir dir;
  Mesh m = sample_mesh();
  m.point_data.push_back({"t", 1, std::vector<double>(m.points.size(), 1.0)});
  CaptureLog err;
  write_mesh(m, dir / "d.node", err);
  CHECK(err.text() == "warning: '" + (dir / "d.node").string() +
                          "': the mesh's node and element sets and point data are not written (the format has no place for "
                          "them)\nhelp: write a .vtu to keep them\n");
}

TEST_CASE("ANSYS files with touching numbers, free format and wide ids are read", "[io][ansys]") {
  TempDir dir;
  write_text(dir / "t.node", std::string(kCubeNodes) + "       9 0.5000000000000E+00-0.2500000000000E+00-0.1250000000000E+01\n");
  write_text(dir / "t.elem", elem_line({1, 2, 3, 4, 5, 6, 7, 8}, 1));
  auto t = read_mesh(dir / "t.node");
  CHECK(t->points[8] == std::array<double, 3>{0.5, -0.25, -1.25});
  // Free format nodes; ids of six digits filling their fixed element columns.
  std::string nodes;
  for (int i = 0; i < 8; ++i)
    nodes += std::to_string(100001 + i) + "  " + std::to_string(i & 1 ? 1 : 0) + "  " + std::to_string((i % 4) / 2 ? 1 : 0) + "  " +
             std::to_string(i / 4) + "\n";
  write_text(dir / "w.node", nodes);
  write_text(dir / "w.elem", "100001100002100004100003100005100006100008100007     1     1     1     1     0     1\n");
  auto w = read_mesh(dir / "w.node");
  REQUIRE(w->cell_count() == 1);
  CHECK(cell_nodes(*w, 0) == std::vector<std::int64_t>{0, 1, 3, 2, 4, 5, 7, 6});
  CHECK(nodes::mesh::mesh_quality(*w)[0].min_det > 0);
}

TEST_CASE("inverted ANSYS elements are counted and warned about, not flipped", "[io][ansys]") {
  TempDir dir;
  write_text(dir / "i.node", kCubeNodes);
  write_text(dir / "i.elem", elem_line({1, 4, 3, 2, 5, 8, 7, 6}, 1));  // bottom face clockwise
  CaptureLog err;
  auto m = read_mesh(dir / "i.node", {}, err);
  CHECK(err.text() == "warning: '" + (dir / "i.node").string() +
                          "': 1 of 1 elements are inverted or degenerate (a corner Jacobian <= 0), the first is element 1 "
                          "(1-based, in file order)\nhelp: check the element node order the file was written with; morphflow "
                          "keeps the elements as they are\n");
  CHECK(cell_nodes(*m, 0) == std::vector<std::int64_t>{0, 3, 2, 1, 4, 7, 6, 5});
}

TEST_CASE("ANSYS reading errors name the file and line", "[io][ansys][errors]") {
  TempDir dir;
  write_text(dir / "a.node", "1 0 0 0\n2 1 0 0\n3 x 0 0\n");
  write_text(dir / "a.elem", elem_line({1, 2, 3, 4, 5, 6, 7, 8}, 1));
  CHECK(mesh_error(dir / "a.node") == (dir / "a.node").string() + ":3: cannot read the node line '3 x 0 0'");

  write_text(dir / "b.node", kCubeNodes);
  write_text(dir / "b.elem", elem_line({1, 2, 3, 4, 5, 6, 7, 8}, 1) + elem_line({1, 2, 3, 4, 5, 6, 7, 99}, 2));
  CHECK(mesh_error(dir / "b.node") == (dir / "b.elem").string() + ":2: the element refers to node 99, which is not in '" +
                                          (dir / "b.node").string() + "'");

  write_text(dir / "c.node", kCubeNodes);
  CHECK(mesh_error(dir / "c.node") == "cannot open '" + (dir / "c.elem").string() + "', the other half of the ANSYS mesh '" +
                                          (dir / "c.node").string() + "': no such file");

  write_text(dir / "d.node", "1 0 0 0\n1 1 0 0\n");
  write_text(dir / "d.elem", "");
  CHECK(mesh_error(dir / "d.node") == (dir / "d.node").string() + ":2: node 1 is defined twice");

  write_text(dir / "e.node", kCubeNodes);
  write_text(dir / "e.elem", elem_line({1, 2, 3, 4, 5, 6, 7, 8}, 1) + "     1     2     3     4     5     6     7     8     1\n");
  CHECK(mesh_error(dir / "e.node") == (dir / "e.elem").string() + ":2: the element has 1 attribute columns but the first one has 6");

  write_text(dir / "f.node", kCubeNodes);
  write_text(dir / "f.elem", elem_line({1, 2, 3, 4, 5, 5, 5, 5}, 1));
  CHECK(mesh_error(dir / "f.node") ==
        (dir / "f.elem").string() + ":1: the element is a pyramid (one face collapsed to a point), which morphflow does not support");

  write_text(dir / "g.node", kCubeNodes);
  write_text(dir / "g.elem", "     1     2     3\n");
  CHECK(mesh_error(dir / "g.node") == (dir / "g.elem").string() + ":1: cannot read the element line '1     2     3'");

  Mesh tri;
  tri.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.add_cell(CellType::Triangle, {0, 1, 2});
  CHECK_THROWS_WITH(write_mesh(tri, dir / "tri.node"), Contains("element 1 is a triangle"));
  CHECK(!fs::exists(dir / "tri.node"));
  CHECK(!fs::exists(dir / "tri.elem"));
}

TEST_CASE("binary data or an endless line in an ANSYS file is refused as not a valid file, with file and line",
          "[io][ansys][errors]") {
  TempDir dir;
  write_text(dir / "b.node", std::string(kCubeNodes) + std::string("9 0 0 \0\x01\x02 0\n", 12));
  write_text(dir / "b.elem", elem_line({1, 2, 3, 4, 5, 6, 7, 8}, 1));
  CHECK(mesh_error(dir / "b.node") ==
        (dir / "b.node").string() + ":9: not a valid ANSYS .node file: byte 0x00 in column 7 is not text");
  write_text(dir / "b.node", kCubeNodes);
  write_text(dir / "b.elem", std::string("\x7f" "ELF\x02\x01\x01", 7));
  CHECK(mesh_error(dir / "b.node") ==
        (dir / "b.elem").string() + ":1: not a valid ANSYS .elem file: byte 0x7f in column 1 is not text");
  // A line is read whole before it is parsed: a file without line breaks must not fill memory.
  write_text(dir / "b.elem", std::string(3 << 20, '1'));
  CHECK(mesh_error(dir / "b.node") ==
        (dir / "b.elem").string() + ":1: not a valid ANSYS .elem file: the line is longer than 1048576 characters");
  // Lines quoted in errors are cut.
  write_text(dir / "b.elem", std::string(200, 'x') + "\n");
  CHECK(mesh_error(dir / "b.node") == (dir / "b.elem").string() + ":1: cannot read the element line '" + std::string(77, 'x') + "...'");
}
