// Tests of nodes/io/legacy_vtk_check: the cell formats before and after 5.0 still read; counts that do not
// fit the file or the memory limit, and cell lists VTK would walk past, fail with file:line.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kPoints = "POINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n";

// One unit-cube hexahedron in the cell format before 5.0 (CELLS on line 7, CELL_TYPES on 9, FIELD on 16).
const std::string kHex = "# vtk DataFile Version 3.0\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\n" + kPoints +
                         "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n"
                         "POINT_DATA 8\nSCALARS t float 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n"
                         "CELL_DATA 1\nFIELD FieldData 1\nm 1 1 int\n5\n";

// The same in the format of 5.0 and later (OFFSETS on line 8).
const std::string kHex5 = "# vtk DataFile Version 5.1\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\n" + kPoints +
                          "CELLS 2 8\nOFFSETS vtktypeint64\n0 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7\n"
                          "CELL_TYPES 1\n12\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("legacy .vtk files with either cell format, ASCII or binary, still read", "[io][vtk]") {
  TempDir dir;
  for (const auto& [name, text] : {std::pair{"hex3.vtk", kHex}, std::pair{"hex5.vtk", kHex5}}) {
    write_text(dir / name, text);
    auto m = read_mesh(dir / name);
    CHECK(m->points.size() == 8);
    CHECK(m->connectivity == std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
  }
  write_mesh(sample_mesh(), dir / "binary.vtk");
  CHECK(read_mesh(dir / "binary.vtk")->cell_count() == 3);
}

TEST_CASE("legacy .vtk counts that do not fit the file or the memory limit are refused with file and line",
          "[io][vtk][errors]") {
  TempDir dir;
  const std::string path = (dir / "bad.vtk").string();
  auto error_for = [&](const std::string& text) {
    write_text(dir / "bad.vtk", text);
    return mesh_error(dir / "bad.vtk");
  };
  const std::string big = replaced(kHex, "POINTS 8 float", "POINTS 90000000 float");
  const auto left = big.size() - (big.find("POINTS 90000000 float") + std::string("POINTS 90000000 float").size());
  CHECK(error_for(big) ==
        path + ":5: POINTS 90000000 float needs 270000000 numbers, but only " + std::to_string(left) + " bytes are left in the file");
  // VTK crashed on a negative count.
  CHECK(error_for(replaced(kHex, "POINTS 8", "POINTS -5")) == path + ":5: POINTS: '-5' is not a count (a whole number >= 0)");
  CHECK_THAT(error_for(replaced(kHex, "POINTS 8", "POINTS 99999999999999999")),
             StartsWith("'" + path + "' (line 5: POINTS 99999999999999999 float) needs "));
  CHECK_THAT(error_for(replaced(kHex, "POINTS 8", "POINTS 99999999999999999")), Contains(" of memory, more than the limit of "));
  // VTK spent half a minute on a field of 99999999 arrays.
  CHECK_THAT(error_for(replaced(kHex, "FieldData 1", "FieldData 99999999")),
             StartsWith(path + ":16: FIELD FieldData 99999999 lists more arrays than the "));

  write_mesh(sample_mesh(), dir / "good.vtk");
  const std::string binary = read_text(dir / "good.vtk");
  CHECK_THAT(error_for(replaced(binary, "POINTS 12 double", "POINTS 90000000 double")),
             StartsWith(path + ":5: POINTS 90000000 double needs 2160000000 bytes, but only "));
  const std::string cut = binary.substr(0, binary.find("CELL_TYPES") - 10);  // in the cell list
  CHECK_THAT(error_for(cut), StartsWith(path + ":"));
  CHECK_THAT(error_for(cut), Contains(": CELLS 3 21 needs 84 bytes, but only "));
}

TEST_CASE("a legacy .vtk cell list that VTK would walk past is refused", "[io][vtk][errors]") {
  TempDir dir;
  const std::string path = (dir / "bad.vtk").string();
  auto error_for = [&](const std::string& text) {
    write_text(dir / "bad.vtk", text);
    return mesh_error(dir / "bad.vtk");
  };
  // A word among the numbers: VTK's reads failed silently and it then wrote through a null pointer
  // (found by fuzz_legacy_vtk: a point list one short, "CELLS2 1 0" taken as three coordinates).
  CHECK(error_for(replaced(kHex, "0 1 1\nCELLS 1 9", "0 1\nCELLS2 1 0\nCELLS 1 9")) ==
        path + ":5: POINTS 8 float: value 24 of 24 is 'CELLS2', not a number");
  // POINTS but no CELLS: VTK read through a null pointer (found by fuzz_legacy_vtk).
  CHECK(error_for(replaced(kHex, "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n", "")) ==
        path + ":7: the unstructured grid has no CELLS section before its point or cell data");
  // A dataset-level FIELD whose array has no known type: VTK's ReadFieldData returned null and the reader
  // dereferenced it (found by fuzz_legacy_vtk).
  CHECK(error_for(replaced(kHex, "DATASET UNSTRUCTURED_GRID\n", "DATASET UNSTRUCTURED_GRID\nFIELD fd 1\nm 1 1 0\n5\n")) ==
        path + ":6: FIELD fd: field array m 1 1 0: '0' is not a VTK data type (float, double, int, ...)");
  // Before 5.0: a node count per cell; VTK read and wrote past its buffers.
  CHECK(error_for(replaced(kHex, "\n8 0 1", "\n80 0 1")) == path + ":7: CELLS 1 9: cell 1 has 80 nodes, but 8 numbers are left in the list");
  CHECK(error_for(replaced(kHex, "CELLS 1 9", "CELLS 2 9")) == path + ":7: CELLS 2 9: cell 2 starts after the 9 numbers");
  CHECK(error_for(replaced(kHex, "CELLS 1 9\n8 0 1 2 3 4 5 6 7", "CELLS 1 10\n8 0 1 2 3 4 5 6 7 0")) ==
        path + ":7: CELLS 1 10: the 1 cells hold 9 numbers, not 10");
  CHECK(error_for(replaced(kHex, "CELL_TYPES 1\n12", "CELL_TYPES 2\n12 12")) ==
        path + ":9: CELL_TYPES 2 does not match the 1 cells of CELLS (line 7)");
  CHECK(error_for(replaced(kHex, "CELL_TYPES 1\n12", "CELL_TYPES 1\n42")) ==
        path + ":9: CELL_TYPES 1: cell 1 is a VTK polyhedron (type 42), which morphflow does not support");
  // From 5.0: offsets from 0 to the connectivity's length.
  CHECK(error_for(replaced(kHex5, "\n0 8\n", "\n0 9\n")) ==
        path + ":8: OFFSETS vtktypeint64 of CELLS 2 8: the last offset is 9, not the connectivity's length 8");
  CHECK(error_for(replaced(kHex5, "\n0 8\n", "\n1 8\n")) == path + ":8: OFFSETS vtktypeint64 of CELLS 2 8: offset 1 is 1, not 0");
  CHECK(error_for(replaced(kHex5, "CELLS 2 8\nOFFSETS vtktypeint64\n0 8", "CELLS 3 8\nOFFSETS vtktypeint64\n0 9 8")) ==
        path + ":8: OFFSETS vtktypeint64 of CELLS 3 8: offset 3 is 8, below the one before (9)");
  CHECK(error_for(replaced(kHex5, "CELL_TYPES 1", "CELL_TYPES 0")) == path + ":12: CELL_TYPES 0 does not match the 1 cells of CELLS (line 7)");
}
