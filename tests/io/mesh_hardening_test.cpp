// Tests of what all mesh readers share (nodes/io/mesh_checks, nodes/io/read_options): an empty mesh is an
// error unless the read option allow_empty asks for one, and random bytes are named as not a valid file.
#include <catch2/catch.hpp>

#include <random>

#include "io_test_util.h"
#include "mesh_test_util.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const char* const kCubeNodes = "1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n";

// Files that hold a well-formed mesh without nodes or elements, one per format.
std::vector<std::pair<std::string, std::string>> empty_files() {
  return {{"zero.inp", ""},
          {"zero.node", ""},
          {"comments.inp", "** nothing but a comment\n*Heading\n an empty model\n"},
          {"empty.feb", "<febio_spec version=\"4.0\"><Mesh></Mesh></febio_spec>\n"},
          {"empty.vtk", "# vtk DataFile Version 3.0\nempty\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\n"}};
}

// The files above, and an empty mesh as morphflow writes it in every format that can hold one.
void write_empty_files(const TempDir& dir) {
  write_text(dir / "zero.elem", "");
  for (const auto& [name, text] : empty_files()) write_text(dir / name, text);
  for (const auto* name : {"written.vtu", "written.vtk", "written.inp", "written.feb"}) write_mesh(Mesh{}, dir / name);
}

std::vector<std::string> empty_names() {
  std::vector<std::string> names = {"written.vtu", "written.vtk", "written.inp", "written.feb"};
  for (const auto& [name, text] : empty_files()) names.push_back(name);
  return names;
}

}  // namespace

TEST_CASE("an empty file, or a mesh without nodes or elements, is an error in every mesh format", "[io][mesh][errors]") {
  TempDir dir;
  write_empty_files(dir);
  for (const auto& name : empty_names()) {
    INFO(name);
    CHECK(mesh_error(dir / name) == "'" + (dir / name).string() + "' holds no nodes and no elements");
  }
  write_text(dir / "nodes.node", kCubeNodes);
  write_text(dir / "nodes.elem", "\n");
  CHECK(mesh_error(dir / "nodes.node") == "'" + (dir / "nodes.node").string() + "' holds 8 nodes and no elements");
  try {
    read_mesh(dir / "zero.inp");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.help() == "check that it is the mesh you meant (an empty or cut file reads as no mesh); if an empty mesh is "
                      "meant, give the read option allow_empty: true");
  }
}

TEST_CASE("the read option allow_empty: true reads an empty mesh, and takes only true or false", "[io][mesh]") {
  TempDir dir;
  write_empty_files(dir);
  for (const auto& name : empty_names()) {
    INFO(name);
    auto m = read_mesh(dir / name, {{"allow_empty", "true"}});
    CHECK(m->points.empty());
    CHECK(m->cell_count() == 0);
    CHECK(mesh_error(dir / name, {{"allow_empty", "false"}}) == "'" + (dir / name).string() + "' holds no nodes and no elements");
  }
  const std::string path = (dir / "zero.inp").string();
  CHECK(mesh_error(dir / "zero.inp", {{"allow_empty", "yes"}}) ==
        "read option allow_empty = 'yes' for '" + path + "' is neither true nor false");
  try {
    read_mesh(dir / "zero.inp", {{"allow_emtpy", "true"}});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "unknown read option 'allow_emtpy' for '" + path + "'");
    CHECK(e.help() == "did you mean 'allow_empty'?");
  }
  try {
    read_mesh(dir / "zero.inp", {{"colour", "red"}});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.help() == "the options are units (m, cm, mm, um), scale (a factor) and allow_empty");
  }
}

TEST_CASE("random bytes in any mesh format are named as not a valid file of that format", "[io][mesh][errors]") {
  TempDir dir;
  std::mt19937 random(7);
  std::string bytes(4096, '\0');
  for (auto& b : bytes) b = static_cast<char>(random() & 0xff);
  bytes[0] = 'x', bytes[1] = '\x01';  // so that every format fails on the same, known byte
  for (const auto* name : {"r.inp", "r.node", "r.feb", "r.vtk", "r.vtu"}) write_text(dir / name, bytes);
  write_text(dir / "r.elem", "     1     2     3     4     5     6     7     8\n");
  auto path = [&](const char* name) { return (dir / name).string(); };
  CHECK(mesh_error(dir / "r.inp") == path("r.inp") + ":1: not a valid Abaqus .inp file: byte 0x01 in column 2 is not text");
  CHECK(mesh_error(dir / "r.node") == path("r.node") + ":1: not a valid ANSYS .node file: byte 0x01 in column 2 is not text");
  CHECK(mesh_error(dir / "r.feb") == path("r.feb") + ":1: not a valid FEBio .feb file: malformed XML: not well-formed (invalid token)");
  CHECK(mesh_error(dir / "r.vtk") ==
        "'" + path("r.vtk") + "' is not a legacy VTK file (line 1 does not start with '# vtk DataFile Version')");
  CHECK(mesh_error(dir / "r.vtu") == "'" + path("r.vtu") + "' is not a VTK XML unstructured grid");
}
