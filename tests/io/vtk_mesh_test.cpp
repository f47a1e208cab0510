// Tests of nodes/io/vtu and nodes/io/legacy_vtk: round trips with sets and data, other writers' files, errors.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

Mesh sample_with_data() {
  Mesh m = sample_mesh();
  m.node_sets["empty"] = {};
  DataArray temperature{"temperature", 1, {}};
  DataArray velocity{"velocity", 3, {}};
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    temperature.values.push_back(20.0 + 0.125 * i);
    for (int c = 0; c < 3; ++c) velocity.values.push_back(i * 0.5 - c);
  }
  m.point_data = {temperature, velocity};
  m.cell_data = {{"material", 1, {1, 2, 3}}};
  return m;
}

// A legacy ASCII file as other tools write it (two hexahedra sharing a face, cell data, field data).
const char* const kLegacy =
    "# vtk DataFile Version 3.0\nwritten by hand\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    "POINTS 12 double\n0 0 0  1 0 0  1 1 0  0 1 0  0 0 1  1 0 1  1 1 1  0 1 1  0 0 2  1 0 2  1 1 2  0 1 2\n"
    "CELLS 2 18\n8 0 1 2 3 4 5 6 7\n8 4 5 6 7 8 9 10 11\n"
    "CELL_TYPES 2\n12\n12\n"
    "CELL_DATA 2\nSCALARS element_set:upper unsigned_char 1\nLOOKUP_TABLE default\n0\n1\n";

}  // namespace

TEST_CASE("a .vtu round trip keeps nodes, elements, sets and data arrays", "[io][vtu]") {
  TempDir dir;
  Mesh m = sample_with_data();
  write_mesh(m, dir / "m.vtu");
  auto back = read_mesh(dir / "m.vtu");
  check_same_mesh(*back, m, 0);
  REQUIRE(back->point_data.size() == 2);
  CHECK(back->point_data[0].name == "temperature");
  CHECK(back->point_data[0].values == m.point_data[0].values);
  CHECK(back->point_data[1].components == 3);
  CHECK(back->point_data[1].values == m.point_data[1].values);
  REQUIRE(back->cell_data.size() == 1);
  CHECK(back->cell_data[0].values == m.cell_data[0].values);
  CHECK(dir.files() == std::vector<std::string>{"m.vtu"});
}

TEST_CASE("a legacy .vtk round trip keeps nodes, elements, sets and data arrays", "[io][vtk]") {
  TempDir dir;
  Mesh m = sample_with_data();
  m.element_sets["name with space"] = {0, 1};
  write_mesh(m, dir / "m.vtk");
  CHECK(read_text(dir / "m.vtk").rfind("# vtk DataFile Version 4.2", 0) == 0);
  auto back = read_mesh(dir / "m.vtk");
  check_same_mesh(*back, m, 0);
  REQUIRE(back->point_data.size() == 2);
  CHECK(back->point_data[1].values == m.point_data[1].values);
  CHECK(back->cell_data.at(0).values == m.cell_data[0].values);
}

TEST_CASE("an ASCII legacy file from another tool is read, its masks becoming sets", "[io][vtk]") {
  TempDir dir;
  write_text(dir / "two.vtk", kLegacy);
  auto m = read_mesh(dir / "two.vtk");
  CHECK(m->points.size() == 12);
  CHECK(m->cell_count() == 2);
  CHECK(m->element_sets.at("upper") == std::vector<std::int64_t>{1});
  std::size_t shared = 0;
  CHECK(orientation_conflicts(*m, shared) == 0);
  CHECK(shared == 1);
}

TEST_CASE("VTK mesh reading errors name the file and the problem", "[io][vtu][vtk][errors]") {
  TempDir dir;
  CHECK(mesh_error(dir / "none.vtu") == "cannot open '" + (dir / "none.vtu").string() + "': no such file");

  write_text(dir / "poly.vtk", "# vtk DataFile Version 3.0\npoly\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n0 0 0\n");
  CHECK(mesh_error(dir / "poly.vtk") == "'" + (dir / "poly.vtk").string() + "' holds a VTK polydata, not an unstructured grid");

  write_text(dir / "text.vtk", "hello\n");
  CHECK_THAT(mesh_error(dir / "text.vtk"), Contains("text.vtk' is not a legacy VTK file"));

  std::string pyramid = kLegacy;
  const std::string cells = "CELLS 2 18\n8 0 1 2 3 4 5 6 7\n8 4 5 6 7 8 9 10 11\nCELL_TYPES 2\n12\n12\n";
  pyramid.replace(pyramid.find(cells), cells.size(), "CELLS 2 15\n5 0 1 2 3 4\n8 4 5 6 7 8 9 10 11\nCELL_TYPES 2\n14\n12\n");
  write_text(dir / "pyr.vtk", pyramid);
  CHECK(mesh_error(dir / "pyr.vtk") == "'" + (dir / "pyr.vtk").string() +
                                           "': cell 1 is a VTK vtkPyramid (type 14), which morphflow does not support");

  write_text(dir / "cut.vtk", std::string(kLegacy).substr(0, 150));
  CHECK(mesh_error(dir / "cut.vtk") == (dir / "cut.vtk").string() + ":5: POINTS 12 double needs 36 numbers, but only 59 bytes are left in the file");

  write_text(dir / "image.vtu", "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\"><ImageData/></VTKFile>\n");
  CHECK(mesh_error(dir / "image.vtu") == "'" + (dir / "image.vtu").string() + "' is not a VTK XML unstructured grid");

  Mesh m = sample_with_data();
  write_mesh(m, dir / "cut.vtu");
  fs::resize_file(dir / "cut.vtu", fs::file_size(dir / "cut.vtu") / 2);
  CHECK_THAT(mesh_error(dir / "cut.vtu"), StartsWith((dir / "cut.vtu").string() + ":"));
  CHECK_THAT(mesh_error(dir / "cut.vtu"), Contains(": not a valid VTK XML file: malformed XML: "));
  // Cut in the appended data: the arrays no longer fit.
  write_mesh(m, dir / "cut.vtu");
  fs::resize_file(dir / "cut.vtu", fs::file_size(dir / "cut.vtu") - 200);
  CHECK_THAT(mesh_error(dir / "cut.vtu"), Contains(" of the appended data, which holds only "));
}
