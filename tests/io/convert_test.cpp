// Tests of nodes/io/convert: whole-file conversion (morphflow convert) and summaries (morphflow info).
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh_test_util.h"
#include "nodes/io/convert.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;
using mf::nodes::io::convert_file;
using mf::nodes::io::describe_file;
using Catch::Matchers::Contains;

namespace {

Image small_image() {
  Grid g;
  g.dims = {3, 4, 2};
  g.spacing = {0.5, 1.5, 2.0};
  g.origin = {10, -20, 30};
  g.direction = {-1, 0, 0, 0, 0, 1, 0, -1, 0};  // i -> L, j -> I, k -> A
  Image img(g);
  for (std::size_t v = 0; v < img.data.size(); ++v) img.data[v] = static_cast<float>(v) - 4.5f;
  return img;
}

}  // namespace

TEST_CASE("convert keeps every voxel's world position between NIfTI and MetaImage", "[io][convert]") {
  TempDir dir;
  Image img = small_image();
  io_registry().writer_for("image", dir / "a.nii.gz")->write(img, dir / "a.nii.gz");
  convert_file(io_registry(), dir / "a.nii.gz", dir / "b.mhd");
  convert_file(io_registry(), dir / "b.mhd", dir / "c.nii");
  for (const char* name : {"b.mhd", "c.nii"}) {
    auto back = std::dynamic_pointer_cast<const Image>(nodes::io::read_any(io_registry(), dir / name));
    REQUIRE(back);
    CHECK(back->grid.same_geometry(img.grid, 1e-5));
    CHECK(back->data == img.data);
  }
}

TEST_CASE("convert finds the field in a vector NIfTI and scales lengths", "[io][convert]") {
  TempDir dir;
  Field field(small_image().grid);
  for (std::size_t i = 0; i < field.data.size(); ++i) field.data[i] = static_cast<float>(i % 7) - 3;
  io_registry().writer_for("field", dir / "u.nii")->write(field, dir / "u.nii");
  convert_file(io_registry(), dir / "u.nii", dir / "u.mha", 10.0);
  auto back = std::dynamic_pointer_cast<const Field>(nodes::io::read_any(io_registry(), dir / "u.mha"));
  REQUIRE(back);
  CHECK(back->grid.spacing[1] == Approx(15.0));
  CHECK(back->grid.origin[2] == Approx(300.0));
  for (std::size_t i = 0; i < field.data.size(); ++i) REQUIRE(back->data[i] == Approx(10 * field.data[i]));
}

TEST_CASE("convert moves the shared face mesh between every mesh format, in mm", "[io][convert][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  TempDir dir;
  auto face = read_mesh(shared_data() / "mesh" / "face.node");
  {
    CaptureLog err;
    convert_file(io_registry(), shared_data() / "mesh" / "face.node", dir / "face.inp", 1000.0, err);
    CHECK_THAT(err.text(), Contains("face.inp': the mesh's cell data are not written"));
  }
  convert_file(io_registry(), dir / "face.inp", dir / "face.feb");
  convert_file(io_registry(), dir / "face.feb", dir / "face.vtk");
  convert_file(io_registry(), dir / "face.vtk", dir / "face.vtu");
  {
    CaptureLog err;
    convert_file(io_registry(), dir / "face.vtu", dir / "out.node", 1.0, err);
    CHECK_THAT(err.text(), Contains("out.node': the mesh's node and element sets are not written"));
  }
  auto back = read_mesh(dir / "out.node");
  CHECK(back->cell_types == face->cell_types);
  CHECK(back->connectivity == face->connectivity);
  for (std::size_t i = 0; i < face->points.size(); i += 97)
    for (int k = 0; k < 3; ++k) CHECK(back->points[i][k] == Approx(1000 * face->points[i][k]).epsilon(1e-12));
  for (const auto& q : nodes::mesh::mesh_quality(*back)) REQUIRE(q.min_det > 0);
  // The .feb parts (runs of one element type) travel on as element sets through the VTK formats.
  auto vtu = read_mesh(dir / "face.vtu");
  std::map<std::string, std::size_t> parts;
  for (const auto& [name, ids] : vtu->element_sets) parts[name] = ids.size();
  CHECK(parts == std::map<std::string, std::size_t>{{"part1", 3012}, {"part2", 159}, {"part3", 3012}, {"part4", 159}});
}

TEST_CASE("convert names what cannot be read or written", "[io][convert][errors]") {
  TempDir dir;
  Image img = small_image();
  io_registry().writer_for("image", dir / "a.nii")->write(img, dir / "a.nii");
  try {
    convert_file(io_registry(), dir / "a.nii", dir / "a.vtu");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "cannot write the image read from '" + (dir / "a.nii").string() + "' to '" + (dir / "a.vtu").string() + "'");
    CHECK(e.help() == "a image can be written as: .mfv .nii .nii.gz .mha .mhd");
  }
  CHECK(!fs::exists(dir / "a.vtu"));
  CHECK_THROWS_WITH(convert_file(io_registry(), dir / "a.xyz", dir / "b.nii"), "cannot open '" + (dir / "a.xyz").string() + "': no such file");
  write_text(dir / "a.xyz", "neither an image nor a mesh");
  CHECK_THROWS_WITH(convert_file(io_registry(), dir / "a.xyz", dir / "b.nii"),
                    "no reader for '" + (dir / "a.xyz").string() + "': neither its name nor its content is of a known format");
  CHECK_THROWS_WITH(convert_file(io_registry(), dir / "a.nii", dir / "b.nii", -1.0), "scale -1 is not a positive number");
  CHECK_THROWS_WITH(convert_file(io_registry(), dir / "none.nii", dir / "b.nii"),
                    "cannot open '" + (dir / "none.nii").string() + "': no such file");
}

TEST_CASE("describe_file summarises an image's geometry and values", "[io][info]") {
  TempDir dir;
  Image img = small_image();
  io_registry().writer_for("image", dir / "a.mha")->write(img, dir / "a.mha");
  CHECK(describe_file(io_registry(), dir / "a.mha") ==
        (dir / "a.mha").string() +
            ": image\n"
            "  dims: 3 x 4 x 2\n"
            "  spacing: 0.5 x 1.5 x 2 mm\n"
            "  origin: 10, -20, 30 mm (RAS, centre of voxel 0,0,0)\n"
            "  direction: [-1 0 0; 0 0 1; 0 -1 0] (columns: voxel axes in RAS), axis codes LIA\n"
            "  value range: [-4.5, 18.5]\n");
}

TEST_CASE("describe_file summarises a mesh's elements, sets and quality", "[io][info]") {
  TempDir dir;
  write_mesh(sample_mesh(), dir / "m.vtu");
  auto text = describe_file(io_registry(), dir / "m.vtu");
  CHECK_THAT(text, Contains(": mesh\n  nodes: 12\n  elements: 3 (1 hexahedron, 1 tetra, 1 wedge)\n"));
  CHECK_THAT(text, Contains("  node sets: base (4), tip (1)\n  element sets: roof (1), solid (2)\n"));
  CHECK_THAT(text, Contains("  bounding box: [0, 2] x [0, 1] x [0, 1.75]\n"));
  CHECK_THAT(text, Contains("  corner jacobian: min 0.75, max 1.5 (length^3)\n"));
  CHECK_THAT(text, Contains("  inverted or degenerate elements: 0\n"));
}

TEST_CASE("describe_file reports the shared face mesh", "[io][info][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  auto text = describe_file(io_registry(), shared_data() / "mesh" / "face.elem");
  std::cout << text;
  CHECK_THAT(text, Contains("  nodes: 8720\n  elements: 6342 (6024 hexahedron, 318 wedge)\n"));
  CHECK_THAT(text, Contains("  inverted or degenerate elements: 0\n"));
}
