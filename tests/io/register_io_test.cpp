// Tests of nodes/io/register_io: readers chosen by content for files without an extension, and the
// readers' and writers' warnings going to their context.
#include <catch2/catch.hpp>

#include <cstring>

#include "io_test_util.h"
#include "mesh_test_util.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;

namespace {

Image test_image() {
  Grid g;
  g.dims = {4, 3, 2};
  g.spacing = {0.5, 1.0, 2.0};
  g.origin = {1, -2, 3};
  Image img(g);
  for (std::size_t v = 0; v < img.data.size(); ++v) img.data[v] = static_cast<float>(v) * 0.25f - 1.0f;
  return img;
}

void write_through_registry(const Value& value, const fs::path& path) {
  const FileWriter* w = io_registry().writer_for(std::string(value.type_name()), path);
  REQUIRE(w);
  w->write(value, path);
}

ValuePtr read_through_registry(const std::string& type, const fs::path& path) {
  const FileReader* r = io_registry().reader_for(type, path);
  REQUIRE(r);
  return r->read(path, {});
}

// The extensions of the reader picked for a file holding `bytes`, or "none".
std::string picked(const TempDir& dir, const std::string& type, const std::string& bytes) {
  write_text(dir / "blob", bytes);
  const FileReader* r = io_registry().reader_for(type, dir / "blob");
  if (!r) return "none";
  std::string s;
  for (const auto& e : r->extensions) s += (s.empty() ? "" : " ") + e;
  return s;
}

const char* kInvertedTet =
    "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n"
    "*Element, type=C3D4\n1, 1, 3, 2, 4\n";

}  // namespace

TEST_CASE("every volume and mesh format is read by its content when the file has no extension", "[io][sniff]") {
  TempDir dir;
  const Image img = test_image();
  for (const char* ext : {".nii", ".nii.gz", ".mha"}) {
    INFO(ext);
    write_through_registry(img, dir / (std::string("v") + ext));
    fs::rename(dir / (std::string("v") + ext), dir / "SHA256-s100--volume");
    CHECK(read_through_registry("image", dir / "SHA256-s100--volume")->digest() == img.digest());
  }
  // A .mhd header without its extension still finds the data file it names.
  write_through_registry(img, dir / "split.mhd");
  fs::rename(dir / "split.mhd", dir / "header");
  CHECK(read_through_registry("image", dir / "header")->digest() == img.digest());

  Field field(img.grid);
  for (std::size_t v = 0; v < field.data.size(); ++v) field.data[v] = static_cast<float>(v % 7) - 3.0f;
  write_through_registry(field, dir / "u.nii.gz");
  fs::rename(dir / "u.nii.gz", dir / "displacement");
  const auto back = std::dynamic_pointer_cast<const Field>(read_through_registry("field", dir / "displacement"));
  REQUIRE(back);
  CHECK(back->grid.same_geometry(field.grid, 1e-5));
  CHECK(back->data == field.data);

  const Mesh mesh = sample_mesh();
  for (const char* ext : {".vtu", ".vtk"}) {
    INFO(ext);
    write_mesh(mesh, dir / (std::string("m") + ext));
    fs::rename(dir / (std::string("m") + ext), dir / "MD5-s200--mesh");
    const auto back = std::dynamic_pointer_cast<const Mesh>(read_through_registry("mesh", dir / "MD5-s200--mesh"));
    REQUIRE(back);
    check_same_mesh(*back, mesh);
  }
}

TEST_CASE("the content sniffers tell the formats apart from their first bytes", "[io][sniff]") {
  TempDir dir;
  std::string nifti1(352, '\0');
  std::memcpy(&nifti1[344], "n+1\0", 4);
  std::string nifti2(544, '\0');
  std::memcpy(&nifti2[4], "n+2\0", 4);
  CHECK(picked(dir, "image", nifti1) == ".nii .nii.gz");
  CHECK(picked(dir, "image", nifti2) == ".nii .nii.gz");
  CHECK(picked(dir, "field", std::string("\x1f\x8b\x08\0", 4) + "gzip") == ".nii .nii.gz");
  CHECK(picked(dir, "image", "ObjectType = Image\nNDims = 3\n") == ".mha .mhd");
  CHECK(picked(dir, "image", "  NDims=3\nDimSize = 1 1 1\n") == ".mha .mhd");
  CHECK(picked(dir, "mesh", "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n") == ".vtu");
  CHECK(picked(dir, "mesh", "# vtk DataFile Version 4.2\nmesh\nASCII\n") == ".vtk");
  CHECK(picked(dir, "image", "MyNDims = 3\n") == "none");
  CHECK(picked(dir, "image", "# vtk DataFile Version 4.2\n") == "none");  // a mesh format, not an image one
  CHECK(picked(dir, "mesh", "*Node\n1, 0, 0, 0\n") == "none");               // Abaqus is known by name only
  CHECK(picked(dir, "image", "") == "none");
}

TEST_CASE("mesh readers and writers give their warnings to their context, not to stderr", "[io][warnings]") {
  TempDir dir;
  write_text(dir / "tet.inp", kInvertedTet);
  Mesh with_sets = sample_mesh();
  CaptureStderr err;
  CaptureLog read_log, write_log;
  read_mesh(dir / "tet.inp", {}, read_log);
  write_mesh(with_sets, dir / "out.node", write_log);
  CHECK(err.text().empty());
  CHECK(read_log.text() == "warning: '" + (dir / "tet.inp").string() +
                               "': 1 of 1 elements are inverted or degenerate (a corner Jacobian <= 0), the first is "
                               "element 1 (1-based, in file order)\nhelp: check the element node order the file was "
                               "written with; morphflow keeps the elements as they are\n");
  CHECK(write_log.text() == "warning: '" + (dir / "out.node").string() +
                                "': the mesh's node and element sets are not written (the format has no place for "
                                "them)\nhelp: write a .vtu to keep them\n");
}
