// Tests of nodes/io/stl's reader on damaged files: counts checked against the file's size and the memory
// limit before anything is allocated, coordinates that are not finite, words where numbers are due.
#include <catch2/catch.hpp>

#include <limits>

#include "framework/memory_limit.h"
#include "io_test_util.h"
#include "surface_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::StartsWith;

namespace {


std::string replaced_first(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// A binary STL of `facets` (9 corner coordinates each), its header starting with `title`.
std::string binary_stl(const std::vector<std::array<float, 9>>& facets, const std::string& title = "binary") {
  std::string bytes(80, '\0');
  bytes.replace(0, title.size(), title);
  const auto count = static_cast<std::uint32_t>(facets.size());
  bytes += bytes_of(std::vector<std::uint32_t>{count});
  for (const auto& f : facets) {
    bytes += bytes_of(std::vector<float>{0, 0, 1});  // the normal
    bytes += bytes_of(std::vector<float>(f.begin(), f.end()));
    bytes += std::string(2, '\0');  // attribute byte count
  }
  return bytes;
}

const std::vector<std::array<float, 9>> kSquare = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};

const std::string kAsciiSquare =
    "solid square\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n"
    "  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n"
    "   vertex 0 1 0\n  endloop\n endfacet\nendsolid square\n";

}  // namespace

TEST_CASE("a binary STL whose header starts with 'solid' is read as binary, its size matching the count", "[io][stl]") {
  TempDir dir;
  write_text(dir / "s.stl", binary_stl(kSquare, "solid exported by a CAD tool"));
  const auto s = read_surface_file(dir / "s.stl");
  CHECK(s->points.size() == 4);
  CHECK(s->triangles == std::vector<std::array<std::int64_t, 3>>{{0, 1, 2}, {0, 2, 3}});
  // One byte more or less and the count no longer matches: not binary, and not ASCII either.
  write_text(dir / "s.stl", binary_stl(kSquare, "solid exported by a CAD tool") + "x");
  CHECK_THAT(surface_error(dir / "s.stl"), StartsWith((dir / "s.stl").string() + ":1: not a valid ASCII STL file: byte 0x00 in column "));
  write_text(dir / "t.stl", binary_stl(kSquare).substr(0, 84 + 99));
  CHECK(surface_error(dir / "t.stl") == quoted_path(dir / "t.stl") +
                                         " is not an STL file: 183 bytes, neither a binary STL's 84 + 50 per facet nor ASCII 'solid ...'");
  write_text(dir / "empty.stl", binary_stl({}));
  CHECK(surface_error(dir / "empty.stl") == quoted_path(dir / "empty.stl") + " has no facets");
}

TEST_CASE("an STL coordinate that is not finite is refused with its facet or line", "[io][stl][errors]") {
  TempDir dir;
  auto facets = kSquare;
  facets[1][4] = std::numeric_limits<float>::quiet_NaN();
  write_text(dir / "nan.stl", binary_stl(facets));
  CHECK(surface_error(dir / "nan.stl") ==
        quoted_path(dir / "nan.stl") + ": facet 2 of 2 has a corner coordinate that is not finite (nan)");
  facets[1][4] = -std::numeric_limits<float>::infinity();
  write_text(dir / "inf.stl", binary_stl(facets));
  CHECK(surface_error(dir / "inf.stl") ==
        quoted_path(dir / "inf.stl") + ": facet 2 of 2 has a corner coordinate that is not finite (-inf)");
  const std::string path = (dir / "a.stl").string();
  write_text(dir / "a.stl", replaced_first(kAsciiSquare, "vertex 1 1 0", "vertex 1 nan 0"));
  CHECK(surface_error(dir / "a.stl") == path + ":6: vertex 3 has 'nan', not a finite number");
  write_text(dir / "a.stl", replaced_first(kAsciiSquare, "vertex 1 1 0", "vertex 1 1e999 0"));
  CHECK(surface_error(dir / "a.stl") == path + ":6: vertex 3 has '1e999', not a finite number");
  write_text(dir / "a.stl", replaced_first(kAsciiSquare, "vertex 1 1 0", "vertex 1 1 endloop"));
  CHECK(surface_error(dir / "a.stl") == path + ":6: vertex 3 has 'endloop', not a finite number");
  write_text(dir / "a.stl", "solid x\n vertex 0 0 0\n vertex 1 0 0\n vertex 1 1\n");
  CHECK(surface_error(dir / "a.stl") == quoted_path(dir / "a.stl") + ": vertex 3 does not have three numbers");
}

TEST_CASE("an ASCII STL's name may hold any word, and numbers may have a sign or a D exponent", "[io][stl]") {
  TempDir dir;
  write_text(dir / "a.stl", replaced_first(replaced_first(replaced_first(kAsciiSquare, "solid square", "solid vertex 1 2"),
                                                          "endsolid square", "endsolid vertex"),
                                           "vertex 1 0 0", "vertex +1.0D+00 -0 0"));
  const auto s = read_surface_file(dir / "a.stl");
  CHECK(s->points.size() == 4);
  CHECK(s->points[1] == std::array<double, 3>{1, 0, 0});
  CHECK(s->triangles == std::vector<std::array<std::int64_t, 3>>{{0, 1, 2}, {0, 2, 3}});
}

TEST_CASE("an STL that needs more than the memory limit is refused before its facets are read", "[io][stl][errors]") {
  TempDir dir;
  write_text(dir / "b.stl", binary_stl(kSquare));
  write_text(dir / "a.stl", kAsciiSquare);
  set_max_memory(500);  // 6 corners x 88 bytes = 528
  CHECK_THAT(surface_error(dir / "b.stl"), StartsWith(quoted_path(dir / "b.stl") + " (binary STL: 2 facets) needs 528 B of memory"));
  CHECK_THAT(surface_error(dir / "a.stl"), StartsWith(quoted_path(dir / "a.stl") + " (ASCII STL: 6 vertices) needs 528 B of memory"));
  set_max_memory(0);
  CHECK(read_surface_file(dir / "b.stl")->triangles.size() == 2);
}
