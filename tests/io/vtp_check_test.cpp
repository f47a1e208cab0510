// Tests of nodes/io/vtk_xml_check on poly data (.vtp, read_vtp): every encoding reads, with vertices,
// lines, strips and polygons; corrupt counts, offsets, connectivity and block headers of each cell section
// fail with the file, line and array named before VTK allocates from them.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "framework/memory_limit.h"
#include "io_test_util.h"
#include "surface_test_util.h"
#include "vtk_xml_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kCounts = "NumberOfPoints=\"5\" NumberOfVerts=\"1\" NumberOfLines=\"1\" NumberOfStrips=\"1\" NumberOfPolys=\"1\"";

std::string numbers(const std::vector<double>& values) {
  std::ostringstream s;
  for (double v : values) s << v << " ";
  return s.str();
}

// A unit square (a quad) and a triangle strip beside it, a vertex and a line: five points, one cell in
// each section, a point and a cell array.
std::vector<XmlArray> square_arrays(const std::vector<double>& points) {
  const std::vector<double> distance = {0, 1, 2, 3, 4};
  const std::vector<float> quality = {0.5f, 1, 2, 4};
  const std::vector<std::int64_t> vert = {4}, line = {0, 4}, strip = {1, 4, 2}, quad = {0, 1, 2, 3};
  auto i64 = [](const std::vector<std::int64_t>& v) { return bytes_of(v); };
  auto text = [](const std::vector<std::int64_t>& v) { return numbers(std::vector<double>(v.begin(), v.end())); };
  const std::vector<std::int64_t> one = {1}, two = {2}, three = {3}, four = {4};
  return {{"PointData", "distance", "Float64", 1, bytes_of(distance), numbers(distance)},
          {"CellData", "quality", "Float32", 1, bytes_of(quality), "0.5 1 2 4"},
          {"Points", "Points", "Float64", 3, bytes_of(points), numbers(points)},
          {"Verts", "connectivity", "Int64", 1, i64(vert), text(vert)},
          {"Verts", "offsets", "Int64", 1, i64(one), "1"},
          {"Lines", "connectivity", "Int64", 1, i64(line), text(line)},
          {"Lines", "offsets", "Int64", 1, i64(two), "2"},
          {"Strips", "connectivity", "Int64", 1, i64(strip), text(strip)},
          {"Strips", "offsets", "Int64", 1, i64(three), "3"},
          {"Polys", "connectivity", "Int64", 1, i64(quad), text(quad)},
          {"Polys", "offsets", "Int64", 1, i64(four), "4"}};
}

const std::vector<double> kPoints = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0.5, 0};

std::string square_vtp(const std::string& format, const std::string& encoding = "raw", bool header64 = false,
                       const std::vector<double>& points = kPoints) {
  return vtk_xml_file("PolyData", kCounts, square_arrays(points), format, encoding, header64);
}


}  // namespace

TEST_CASE("a .vtp reads in every uncompressed encoding and header size, polygons and strips as triangles", "[io][vtp]") {
  TempDir dir;
  int n = 0;
  for (const auto& [format, encoding, header64] : std::vector<std::tuple<std::string, std::string, bool>>{
           {"ascii", "raw", false}, {"binary", "raw", false}, {"binary", "raw", true}, {"appended", "raw", false},
           {"appended", "raw", true}, {"appended", "base64", false}, {"appended", "base64", true}}) {
    INFO(format << " " << encoding << (header64 ? " UInt64" : " UInt32"));
    const auto path = dir / ("square" + std::to_string(n++) + ".vtp");
    write_text(path, square_vtp(format, encoding, header64));
    auto s = read_surface_file(path);
    REQUIRE(s->points.size() == 5);
    CHECK(s->points[4] == std::array<double, 3>{2, 0.5, 0});
    // The quad fanned from its first point, then the strip; the vertex and the line are not surface.
    CHECK(s->triangles == std::vector<std::array<std::int64_t, 3>>{{0, 1, 2}, {0, 2, 3}, {1, 4, 2}});
  }
}

TEST_CASE("a .vtp whose piece counts are not counts or too large is refused before VTK allocates", "[io][vtp][errors]") {
  TempDir dir;
  const auto bad = dir / "bad.vtp";
  const std::string path = bad.string();
  const std::string good = square_vtp("appended");
  write_text(bad, replaced(good, "NumberOfPolys=\"1\"", "NumberOfPolys=\"-1\""));
  CHECK(surface_error(bad) == path + ":4: NumberOfPolys=\"-1\" is not a count (a whole number >= 0)");
  write_text(bad, replaced(good, "NumberOfStrips=\"1\"", "NumberOfStrips=\"99999999999999999\""));
  CHECK_THAT(surface_error(bad), StartsWith(quoted_path(bad) + " (NumberOfPoints=\"5\", NumberOfVerts=\"1\", NumberOfLines=\"1\", "
                                         "NumberOfStrips=\"99999999999999999\", NumberOfPolys=\"1\") needs "));
  CHECK_THAT(surface_error(bad), Contains(" of memory, more than the limit of "));
  // Four counts that overflow 64 bits together.
  std::string all = good;
  for (const char* count : {"NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"})
    all = replaced(all, std::string(count) + "=\"1\"", std::string(count) + "=\"9223372036854775807\"");
  write_text(bad, all);
  CHECK_THAT(surface_error(bad), Contains(" needs more than 16 EiB of memory"));
  write_text(bad, replaced(good, "NumberOfPoints=\"5\"", "NumberOfPoints=\"\""));
  CHECK(surface_error(bad) == path + ":4: NumberOfPoints=\"\" is not a count (a whole number >= 0)");
  write_text(bad, replaced(good, "NumberOfPoints=\"5\" ", ""));
  CHECK(surface_error(bad) == path + ":4: <Piece> has no NumberOfPoints attribute");
}

TEST_CASE("a .vtp cell section's offsets must match its count and its last offset sizes the connectivity",
          "[io][vtp][errors]") {
  TempDir dir;
  const auto bad = dir / "bad.vtp";
  const std::string path = bad.string();
  const std::string ascii = square_vtp("ascii");
  auto at = [&](const std::string& file, const std::string& section, const std::string& name) {
    const auto element = file.find("<" + section + ">");
    const auto array = file.find("Name=\"" + name + "\"", element);
    return path + ":" + std::to_string(std::count(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(array), '\n') + 1) +
           ": array '" + name + "' (in <" + section + ">) ";
  };
  // The cell data are sized by the four sections together.
  write_text(bad, replaced(ascii, "0.5 1 2 4", "0.5 1 2"));
  CHECK(surface_error(bad) == at(ascii, "CellData", "quality") +
                                  "holds 3 numbers, but the piece's 4 cells (NumberOfVerts + NumberOfLines + NumberOfStrips "
                                  "+ NumberOfPolys) x 1 component of Float32 need 4");
  // A section's offsets are decoded first: their last value sizes the connectivity.
  write_text(bad, replaced(ascii, "NumberOfStrips=\"1\"", "NumberOfStrips=\"3\""));
  CHECK(surface_error(bad) == at(ascii, "Strips", "offsets") + "holds 1 numbers, but NumberOfStrips=\"3\" x 1 component of Int64 need 3");
  // The last offset of the polygons is what VTK allocates their connectivity from.
  write_text(bad, replaced(ascii, ">\n4\n<", ">\n1000\n<"));
  CHECK(surface_error(bad) == at(ascii, "Polys", "connectivity") +
                               "holds 4 numbers, but the last cell offset (1000) x 1 component of Int64 need 1000");
  write_text(bad, replaced(ascii, ">\n4\n<", ">\n-4\n<"));
  CHECK(surface_error(bad) == at(ascii, "Polys", "offsets") + "ends with the offset -4.000000, which is not a count");
  // Polygons and strips become triangles, which count against the memory limit with VTK's copy.
  write_text(bad, replaced(ascii, ">\n4\n<", ">\n1000\n<"));
  set_max_memory(20000);  // the piece (5 points, 4 cells) and 1000 Int64 values fit, 1000 x (8 + 24) bytes do not
  CHECK_THAT(surface_error(bad), StartsWith(quoted_path(bad) + " (array 'connectivity' (in <Polys>): the last cell offset (1000) x 1 "
                                         "component of Int64) needs 31.2 KiB of memory, more than the limit of "));
  set_max_memory(0);
}

TEST_CASE("a .vtp block header that does not fit the file is refused, naming the array and its section", "[io][vtp][errors]") {
  TempDir dir;
  const auto bad = dir / "bad.vtp";
  const std::string path = bad.string();
  const std::string raw = square_vtp("appended");
  // The blocks in file order: distance, quality, Points, then each section's connectivity and offsets.
  const std::size_t strip_offsets = appended_start(raw) + 4 + 40 + 4 + 16 + 4 + 120 + 4 + 8 + 4 + 8 + 4 + 16 + 4 + 8 + 4 + 24;
  std::string file = raw;
  put_u32(file, strip_offsets, 0xffffffff);
  write_text(bad, file);
  const std::string where = path + ":" + line_of(raw, "Name=\"offsets\" NumberOfComponents=\"1\" format=\"appended\" offset=\"" +
                                                          std::to_string(strip_offsets - appended_start(raw)) + "\"");
  CHECK_THAT(surface_error(bad), StartsWith(where + ": array 'offsets' (in <Strips>) has a data header that says 4294967295 bytes, "
                                                 "but only "));
  put_u32(file, strip_offsets, 4);
  write_text(bad, file);
  CHECK(surface_error(bad) == where + ": array 'offsets' (in <Strips>) holds 4 bytes, but NumberOfStrips=\"1\" x 1 component of Int64 need 8");
  put_u32(file, strip_offsets, 8);
  write_text(bad, file);
  CHECK(surface_error(bad) == "no error");
}

TEST_CASE("a .vtp point that is not finite is refused", "[io][vtp][errors]") {
  TempDir dir;
  auto points = kPoints;
  points[7] = std::numeric_limits<double>::quiet_NaN();
  write_text(dir / "nan.vtp", square_vtp("binary", "raw", false, points));
  CHECK(surface_error(dir / "nan.vtp") == quoted_path(dir / "nan.vtp") + ": point 2 has a coordinate that is not finite (1 nan 0)");
  points[7] = std::numeric_limits<double>::infinity();
  write_text(dir / "inf.vtp", square_vtp("appended", "raw", false, points));
  CHECK(surface_error(dir / "inf.vtp") == quoted_path(dir / "inf.vtp") + ": point 2 has a coordinate that is not finite (1 inf 0)");
}
