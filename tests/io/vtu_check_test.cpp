// Tests of nodes/io/vtu_check: every encoding still reads; corrupt counts, block headers, offsets and
// lengths fail with the file, line and array named instead of a huge allocation or a crash in VTK.
#include <catch2/catch.hpp>

#include "framework/memory_limit.h"
#include "io_test_util.h"
#include "mesh_test_util.h"
#include "vtk_xml_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// A unit-cube hexahedron: Points, then connectivity, offsets and types.
std::vector<XmlArray> hex_arrays() {
  std::vector<double> points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  std::vector<std::int64_t> connectivity = {0, 1, 2, 3, 4, 5, 6, 7}, offsets = {8};
  std::string text;
  for (double p : points) text += std::to_string(p) + " ";
  return {{"Points", "Points", "Float64", 3, bytes_of(points), text},
          {"Cells", "connectivity", "Int64", 1, bytes_of(connectivity), "0 1 2 3 4 5 6 7"},
          {"Cells", "offsets", "Int64", 1, bytes_of(offsets), "8"},
          {"Cells", "types", "UInt8", 1, std::string(1, '\x0c'), "12"}};
}

// The hexahedron as a hand-written .vtu (vtk_xml_file).
std::string hex_vtu(const std::string& format, const std::string& encoding = "raw", bool header64 = false) {
  return vtk_xml_file("UnstructuredGrid", "NumberOfPoints=\"8\" NumberOfCells=\"1\"", hex_arrays(), format, encoding, header64);
}

}  // namespace

TEST_CASE("a .vtu reads in every uncompressed encoding and header size", "[io][vtu]") {
  TempDir dir;
  int n = 0;
  for (const auto& [format, encoding, header64] : std::vector<std::tuple<std::string, std::string, bool>>{
           {"ascii", "raw", false}, {"binary", "raw", false}, {"binary", "raw", true}, {"appended", "raw", false},
           {"appended", "raw", true}, {"appended", "base64", false}, {"appended", "base64", true}}) {
    INFO(format << " " << encoding << (header64 ? " UInt64" : " UInt32"));
    const auto path = dir / ("hex" + std::to_string(n++) + ".vtu");
    write_text(path, hex_vtu(format, encoding, header64));
    auto m = read_mesh(path);
    CHECK(m->points.size() == 8);
    CHECK(m->points[6] == std::array<double, 3>{1, 1, 1});
    CHECK(m->connectivity == std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
  }
}

TEST_CASE("a .vtu compressed block header that claims more than the file holds is refused, naming the array",
          "[io][vtu][errors]") {
  // The morphflow writer's zlib-compressed raw appended data; the first block belongs to the array at offset 0.
  TempDir dir;
  write_mesh(sample_mesh(), dir / "good.vtu");
  const std::string good = read_text(dir / "good.vtu");
  const auto first = good.rfind("Name=\"", good.find("offset=\"0\"")) + 6;
  const std::string name = good.substr(first, good.find('"', first) - first);
  const std::string where = ":" + line_of(good, "Name=\"" + name + "\"") + ": array '" + name + "' (in <PointData>) ";
  const std::size_t at = appended_start(good);  // nblocks, block size, last block size, compressed sizes (UInt32)
  auto error_for = [&](std::size_t word, std::uint32_t value) {
    std::string file = good;
    put_u32(file, at + 4 * word, value);
    write_text(dir / "bad.vtu", file);
    return mesh_error(dir / "bad.vtu");
  };
  const std::string path = (dir / "bad.vtu").string();
  // The file: 26 KB, the header says 0xffffffff; VTK grew past 6 GB before failing.
  CHECK_THAT(error_for(0, 0xffffffff), StartsWith(path + where + "has a compression header that lists 4294967295 blocks, more than the "));
  CHECK_THAT(error_for(0, 0xffffffff), Contains(" bytes that follow in the file can hold"));
  CHECK_THAT(error_for(2, 0xffffffff), StartsWith(path + where + "has a compression header with blocks of 32768 bytes and a last block of 4294967295"));
  CHECK_THAT(error_for(3, 0xffffffff), StartsWith(path + where + "has compressed blocks of 4294967295 bytes in all, but only "));
  // A block smaller than the data: VTK read past its block buffer.
  CHECK_THAT(error_for(1, 1), StartsWith(path + where + "has a compression header with blocks of 1 bytes and a last block of "));
  {  // one full block of 4 GiB from a few bytes: more than deflate can produce
    std::string file = good;
    put_u32(file, at + 4, 0xffffffff);
    put_u32(file, at + 8, 0);
    write_text(dir / "bad.vtu", file);
    CHECK_THAT(mesh_error(dir / "bad.vtu"), StartsWith(path + where + "has compressed block 1 of "));
    CHECK_THAT(mesh_error(dir / "bad.vtu"), Contains(" bytes that claims 4294967295 bytes, more than zlib can expand it to"));
  }
  CHECK(error_for(1, 32768) == "no error");  // the unchanged header still reads
}

TEST_CASE("a .vtu uncompressed block header or array that does not fit the file is refused", "[io][vtu][errors]") {
  TempDir dir;
  const std::string path = (dir / "bad.vtu").string();
  auto error_for = [&](const std::string& file) {
    write_text(dir / "bad.vtu", file);
    return mesh_error(dir / "bad.vtu");
  };
  const std::string raw = hex_vtu("appended");
  const std::string points = ":" + line_of(raw, "Name=\"Points\"") + ": array 'Points' (in <Points>) ";
  std::string huge = raw;
  put_u32(huge, appended_start(raw), 0xffffffff);
  CHECK_THAT(error_for(huge), StartsWith(path + points + "has a data header that says 4294967295 bytes, but only "));
  std::string short_header = raw;
  put_u32(short_header, appended_start(raw), 16);
  CHECK(error_for(short_header) ==
        path + points + "holds 16 bytes, but NumberOfPoints=\"8\" x 3 components of Float64 need 192");
  CHECK(error_for(replaced(raw, "offset=\"0\"", "offset=\"99999\"")) ==
        path + points + "starts at offset 99999 of the appended data, which holds only " +
            std::to_string(raw.find("</AppendedData>") - appended_start(raw)) + " bytes");
  const std::string ascii = hex_vtu("ascii");
  CHECK(error_for(replaced(ascii, "1.000000 1.000000 \n", "\n")) ==
        path + ":" + line_of(ascii, "Name=\"Points\"") +
            ": array 'Points' (in <Points>) holds 22 numbers, but NumberOfPoints=\"8\" x 3 components of Float64 need 24");
  // The last cell offset sizes the connectivity array VTK allocates.
  CHECK(error_for(replaced(ascii, ">\n8\n<", ">\n100000000\n<")) ==
        path + ":" + line_of(ascii, "Name=\"connectivity\"") +
            ": array 'connectivity' (in <Cells>) holds 8 numbers, but the last cell offset (100000000) x 1 component of Int64 "
            "need 100000000");
  // VTK looped for ever on a component count past an int.
  CHECK(error_for(replaced(raw, "Name=\"connectivity\" NumberOfComponents=\"1\"",
                           "Name=\"connectivity\" NumberOfComponents=\"4294967296\"")) ==
        path + ":" + line_of(raw, "Name=\"connectivity\"") +
            ": array 'connectivity' (in <Cells>) has NumberOfComponents=\"4294967296\", which is not a count from 1 to 2147483647");
  const std::string inline_file = hex_vtu("binary");
  const std::string header = base64(bytes_of(std::vector<std::uint32_t>{192})).substr(0, 4);
  CHECK_THAT(error_for(replaced(inline_file, ">\n" + header, ">\n////")),
             StartsWith(path + ":" + line_of(inline_file, "Name=\"Points\"") +
                        ": array 'Points' (in <Points>) has a data header that says "));
  CHECK_THAT(error_for(replaced(inline_file, ">\n" + header, ">\n////")), Contains(" bytes, but only "));
}

TEST_CASE("a .vtu whose NumberOfPoints or NumberOfCells is not a count or too large is refused before VTK allocates",
          "[io][vtu][errors]") {
  TempDir dir;
  const std::string path = (dir / "bad.vtu").string();
  const std::string good = hex_vtu("appended");
  write_text(dir / "bad.vtu", replaced(good, "NumberOfPoints=\"8\"", "NumberOfPoints=\"-5\""));
  CHECK(mesh_error(dir / "bad.vtu") == path + ":4: NumberOfPoints=\"-5\" is not a count (a whole number >= 0)");
  write_text(dir / "bad.vtu", replaced(good, "NumberOfCells=\"1\"", "NumberOfCells=\"99999999999999999\""));
  CHECK_THAT(mesh_error(dir / "bad.vtu"),
             StartsWith("'" + path + "' (NumberOfPoints=\"8\", NumberOfCells=\"99999999999999999\") needs "));
  CHECK_THAT(mesh_error(dir / "bad.vtu"), Contains(" of memory, more than the limit of "));
  // Within the limit, the arrays must still hold what the counts say.
  write_text(dir / "bad.vtu", replaced(good, "NumberOfPoints=\"8\"", "NumberOfPoints=\"1000000\""));
  CHECK(mesh_error(dir / "bad.vtu") == path + ":" + line_of(good, "Name=\"Points\"") +
                                           ": array 'Points' (in <Points>) holds 192 bytes, but NumberOfPoints=\"1000000\" x 3 "
                                           "components of Float64 need 24000000");
  set_max_memory(1000);
  CHECK_THAT(mesh_error(dir / "bad.vtu"), StartsWith("'" + path + "' (NumberOfPoints=\"1000000\", NumberOfCells=\"1\") needs "));
  set_max_memory(0);
}

TEST_CASE("a .vtu nested a million levels deep is refused instead of keeping VTK busy for minutes", "[io][vtu][errors]") {
  TempDir dir;
  std::string deep;
  for (int i = 0; i < 1000000; ++i) deep += "<a>";
  write_text(dir / "deep.vtu", replaced(hex_vtu("ascii"), "<Piece", deep + "<Piece"));
  CHECK(mesh_error(dir / "deep.vtu") ==
        (dir / "deep.vtu").string() + ":4: not a valid VTK XML file: elements nested deeper than 32 levels");
}
