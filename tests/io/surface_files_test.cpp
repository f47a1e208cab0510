// Triangle surfaces as .vtp and .stl: round trips, files from other tools, errors.
#include <catch2/catch.hpp>

#include <cmath>

#include "io_test_util.h"
#include "nodes/types/mesh.h"

using namespace mf;
using namespace mf::test;

namespace {

Surface tetrahedron() {
  Surface s;
  s.points = {{0.1, 0.2, 0.3}, {10.7, 0.2, 0.3}, {0.1, 12.9, 0.3}, {0.1, 0.2, 8.123456789}};
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return s;
}

void write_surface(const Surface& s, const fs::path& path) {
  const FileWriter* writer = io_registry().writer_for("surface", path);
  REQUIRE(writer);
  writer->write(s, path);
}

std::shared_ptr<const Surface> read_surface(const fs::path& path, const ReadOptions& options = {}) {
  const FileReader* reader = io_registry().reader_for("surface", path);
  REQUIRE(reader);
  return std::dynamic_pointer_cast<const Surface>(reader->read(path, options));
}

std::string read_error(const fs::path& path) {
  try {
    read_surface(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// "'path'" (built by appending: GCC 12 warns falsely about "'" + std::string)
std::string quoted(const fs::path& path) {
  std::string q = "'";
  q += path.string();
  q += "'";
  return q;
}

}  // namespace

TEST_CASE("a .vtp round trip keeps the points exactly and the triangles in order", "[io][surface][vtp]") {
  TempDir dir;
  const Surface s = tetrahedron();
  write_surface(s, dir / "s.vtp");
  const auto back = read_surface(dir / "s.vtp");
  REQUIRE(back);
  CHECK(back->points == s.points);
  CHECK(back->triangles == s.triangles);
  CHECK(back->digest() == s.digest());
  CHECK(dir.files() == std::vector<std::string>{"s.vtp"});  // no temporary left
}

TEST_CASE("an .stl round trip keeps the triangles and the points to float precision", "[io][surface][stl]") {
  TempDir dir;
  const Surface s = tetrahedron();
  write_surface(s, dir / "s.stl");
  CHECK(fs::file_size(dir / "s.stl") == 84 + 50 * 4);
  const auto back = read_surface(dir / "s.stl");
  REQUIRE(back);
  REQUIRE(back->points.size() == 4);  // the facets' 12 corners merged back into 4 points (first-use order)
  REQUIRE(back->triangles.size() == 4);
  for (std::size_t t = 0; t < 4; ++t)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k)
        CHECK(back->points[back->triangles[t][c]][k] == Approx(s.points[s.triangles[t][c]][k]).epsilon(1e-7));
  const auto scaled = read_surface(dir / "s.stl", {{"units", "m"}});
  CHECK(scaled->points[2][0] == Approx(10700.0).epsilon(1e-6));
}

TEST_CASE("an ASCII STL and a .vtp of polygons from other tools are read as triangles", "[io][surface]") {
  TempDir dir;
  write_text(dir / "a.stl",
             "solid square\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n"
             "  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n"
             "   vertex 0 1 0\n  endloop\n endfacet\nendsolid square\n");
  const auto stl = read_surface(dir / "a.stl");
  CHECK(stl->points.size() == 4);
  CHECK(stl->triangles == std::vector<std::array<std::int64_t, 3>>{{0, 1, 2}, {0, 2, 3}});
  write_text(dir / "q.vtp", R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="5" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="2">
      <Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 2 0 0</DataArray></Points>
      <Polys>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3 1 4 2</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">4 7</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)");
  const auto vtp = read_surface(dir / "q.vtp");
  CHECK(vtp->points.size() == 5);
  CHECK(vtp->triangles == std::vector<std::array<std::int64_t, 3>>{{0, 1, 2}, {0, 2, 3}, {1, 4, 2}});
}

TEST_CASE("surface reading errors name the file and the problem", "[io][surface][errors]") {
  TempDir dir;
  write_text(dir / "short.stl", std::string(90, 'x'));
  CHECK(read_error(dir / "short.stl") ==
        quoted(dir / "short.stl") + " is not an STL file: 90 bytes, neither a binary STL's 84 + 50 per facet nor ASCII 'solid ...'");
  write_text(dir / "odd.stl", "solid x\n vertex 0 0 0\n vertex 1 0 0\nendsolid\n");
  CHECK(read_error(dir / "odd.stl") == quoted(dir / "odd.stl") + " has 2 vertices, not a positive multiple of 3");
  write_text(dir / "bad.vtp", "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"1\"");
  CHECK_THAT(read_error(dir / "bad.vtp"), Catch::StartsWith((dir / "bad.vtp").string() + ":1: not a valid VTK XML file: malformed XML: "));
  CHECK_THAT(read_error(dir / "missing.vtp"), Catch::Contains("missing.vtp"));
}
