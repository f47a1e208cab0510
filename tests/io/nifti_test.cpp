// Tests of nodes/io/nifti: world positions against nibabel, round trips, vector fields, errors.
#include <catch2/catch.hpp>

#include "framework/error.h"
#include "io_test_util.h"
#include "nifti_fixtures.h"
#include "nodes/io/nifti.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

struct Voxel {
  const char* file;
  std::array<int, 3> ijk;
  double value;
  std::array<double, 3> world;
};

// Recorded with nibabel 5.0: value = img.get_fdata()[i, j, k], world = img.affine @ [i, j, k, 1].
const Voxel kNibabel[] = {
    {"ct/cranium_ct.nii.gz", {128, 128, 54}, 3, {122.499992, 122.499992, 81.000000}},
    {"ct/cranium_ct.nii.gz", {85, 85, 36}, 14, {81.347651, 81.347651, 54.000000}},
    {"ct/cranium_ct.nii.gz", {255, 255, 107}, -995, {244.042954, 244.042954, 160.500000}},
    {"ct/cranium_ct.nii.gz", {161, 178, 0}, 2986, {154.082022, 170.351552, 0.000000}},
    {"mr/colin27_t1.nii.gz", {90, 108, 90}, 33, {0.000000, -17.000000, 19.000000}},
    {"mr/colin27_t1.nii.gz", {60, 72, 60}, 98, {-30.000000, -53.000000, -11.000000}},
    {"mr/colin27_t1.nii.gz", {120, 144, 120}, 68, {30.000000, 19.000000, 49.000000}},
    {"mr/colin27_t1.nii.gz", {15, 133, 3}, 254, {-75.000000, 8.000000, -68.000000}},
    {"mr/icbm152ext_t1_1p6mm.nii.gz", {52, 75, 66}, 44, {1.756336, 28.848737, -36.782012}},
    {"mr/icbm152ext_t1_1p6mm.nii.gz", {34, 50, 44}, 96, {-27.641821, -11.943862, -70.548796}},
    {"mr/icbm152ext_t1_1p6mm.nii.gz", {103, 149, 132}, 0, {85.172146, 149.572491, 64.687616}},
    {"mr/icbm152ext_t1_1p6mm.nii.gz", {35, 69, 2}, 255, {-28.465476, 17.566481, -138.158127}},
    {"mr/seg3d_t1.nii.gz", {80, 116, 80}, 102.400006, {-308.260010, 23.098738, 477.295952}},
    {"mr/seg3d_t1.nii.gz", {53, 77, 53}, 238.933347, {-335.260010, -11.940306, 453.038152}},
    {"mr/seg3d_t1.nii.gz", {159, 231, 159}, 0, {-229.260010, 126.418995, 548.272477}},
    {"mr/seg3d_t1.nii.gz", {0, 85, 2}, 512.00003, {-388.260010, -4.752810, 407.217864}},
    {"mr/stroke_t1.nii.gz", {62, 80, 70}, 158, {5.816979, -16.062234, 7.257813}},
    {"mr/stroke_t1.nii.gz", {82, 106, 93}, 166, {28.678358, 14.691460, 18.944038}},
    {"mr/stroke_t1.nii.gz", {53, 82, 57}, 252, {-4.547874, -17.682786, -4.739839}},
    {"mr/stroke_t2.nii.gz", {62, 80, 70}, 202.792169, {5.816979, -16.062234, 7.257813}},
    {"mr/stroke_t2.nii.gz", {82, 106, 93}, 88.3451033, {28.678358, 14.691460, 18.944038}},
    {"mr/stroke_t2.nii.gz", {57, 62, 63}, 503.968657, {-0.222283, -35.068138, 6.707379}},
};

std::shared_ptr<const Image> read_image(const fs::path& path, const ReadOptions& options = {}) {
  const FileReader* reader = io_registry().reader_for("image", path);
  REQUIRE(reader);
  return std::dynamic_pointer_cast<const Image>(reader->read(path, options));
}

void check_world(const Grid& g, std::array<int, 3> ijk, std::array<double, 3> expected, double tolerance = 1e-4) {
  auto w = g.to_world({double(ijk[0]), double(ijk[1]), double(ijk[2])});
  INFO("voxel " << ijk[0] << "," << ijk[1] << "," << ijk[2]);
  for (int k = 0; k < 3; ++k) CHECK(w[k] == Approx(expected[k]).margin(tolerance));
}

// A small image on a rotated grid with the given direction determinant sign, values i + 10j + 100k.
Image test_image(bool left_handed) {
  Grid g;
  g.dims = {5, 4, 3};
  g.spacing = {1.5, 2.0, 2.5};
  g.origin = {-12.5, 40.25, 7.0};
  const double c = std::cos(0.3), s = std::sin(0.3), z = left_handed ? -1.0 : 1.0;
  g.direction = {c, -s, 0, s, c, 0, 0, 0, z};
  Image img(g);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) img.data[g.index(i, j, k)] = static_cast<float>(i + 10 * j + 100 * k);
  return img;
}

}  // namespace

TEST_CASE("voxel world positions of the shared NIfTI images match nibabel", "[io][nifti][shared]") {
  if (!have_shared_data()) {
    WARN("skipped: ../shared/data absent");
    return;
  }
  std::string last;
  std::shared_ptr<const Image> img;
  for (const auto& v : kNibabel) {
    if (last != v.file) img = read_image(shared_data() / v.file), last = v.file;
    INFO(v.file);
    CHECK(img->at(v.ijk[0], v.ijk[1], v.ijk[2]) == Approx(v.value).margin(1e-3));
    check_world(img->grid, v.ijk, v.world);
  }
}

TEST_CASE("a qform with qfac -1 is read as nibabel reads it", "[io][nifti]") {
  TempDir dir;
  write_qform_qfac_fixture(dir / "q.nii");
  auto img = read_image(dir / "q.nii");
  REQUIRE(img->grid.dims == std::array<std::int64_t, 3>{5, 4, 3});
  // nibabel: affine [[0,-3,0,10],[2,0,0,-20],[0,0,-4,30]], data[i,j,k] = i + 10j + 100k.
  CHECK(img->at(3, 2, 1) == 123);
  CHECK(img->at(0, 0, 2) == 200);
  check_world(img->grid, {0, 0, 0}, {10, -20, 30});
  check_world(img->grid, {4, 0, 0}, {10, -12, 30});
  check_world(img->grid, {0, 3, 0}, {1, -20, 30});
  check_world(img->grid, {0, 0, 2}, {10, -20, 22});
  check_world(img->grid, {3, 2, 1}, {4, -14, 26});
}

TEST_CASE("a sheared sform wins over the qform and scl_slope is applied", "[io][nifti]") {
  TempDir dir;
  write_sform_slope_fixture(dir / "s.nii");
  auto img = read_image(dir / "s.nii");
  // nibabel: get_fdata()[i,j,k] = 2 * raw - 5; affine rows [0,0,-1.5,40], [2,0.1,0,-10], [0,2.5,0,5].
  CHECK(img->at(0, 0, 0) == -5);
  CHECK(img->at(3, 0, 0) == 37);
  CHECK(img->at(0, 2, 0) == 51);
  CHECK(img->at(3, 2, 1) == 135);
  check_world(img->grid, {3, 0, 0}, {40, -4, 5});
  check_world(img->grid, {0, 2, 0}, {40, -9.8, 10});
  check_world(img->grid, {0, 0, 1}, {38.5, -10, 5});
  check_world(img->grid, {3, 2, 1}, {38.5, -3.8, 10});
}

TEST_CASE("a NIfTI in metres is read in millimetres unless units say otherwise", "[io][nifti]") {
  TempDir dir;
  write_metre_fixture(dir / "m.nii");
  auto img = read_image(dir / "m.nii");
  // nibabel (which does not convert units): world (0.012, 0.022, 0.033) m for voxel (2,1,1).
  check_world(img->grid, {2, 1, 1}, {12, 22, 33});
  CHECK(img->at(2, 1, 1) == 5.5f);
  auto as_mm = read_image(dir / "m.nii", {{"units", "mm"}, {"scale", "2"}});
  check_world(as_mm->grid, {2, 1, 1}, {0.024, 0.044, 0.066}, 1e-7);
}

TEST_CASE("a NIfTI without qform and sform uses pixdim alone (NIfTI method 1)", "[io][nifti]") {
  // nibabel falls back to an Analyze-style centred, x-flipped affine here; the NIfTI-1 standard (and
  // nifticlib, ITK) use x = pixdim[1] * i etc.
  TempDir dir;
  write_method1_fixture(dir / "m1.nii");
  auto img = read_image(dir / "m1.nii");
  check_world(img->grid, {1, 1, 1}, {2, 3, 4});
}

TEST_CASE("a NIfTI round trip keeps geometry and values for right- and left-handed grids", "[io][nifti]") {
  TempDir dir;
  for (bool left : {false, true})
    for (const char* name : {"a.nii", "a.nii.gz"}) {
      INFO(name << (left ? " left-handed" : " right-handed"));
      Image img = test_image(left);
      io_registry().writer_for("image", dir / name)->write(img, dir / name);
      auto back = read_image(dir / name);
      CHECK(back->grid.same_geometry(img.grid, 1e-5));
      CHECK(back->data == img.data);
    }
  CHECK(dir.files() == std::vector<std::string>{"a.nii", "a.nii.gz"});  // no temporary files left
}

TEST_CASE("a left-handed grid is written with qfac -1 in the in-memory voxel order", "[io][nifti]") {
  TempDir dir;
  Image img = test_image(true);
  io_registry().writer_for("image", dir / "l.nii")->write(img, dir / "l.nii");
  const std::string bytes = read_text(dir / "l.nii");
  REQUIRE(bytes.size() >= 352 + 4 * 60);
  CHECK(value_at<float>(bytes, 76) == -1.0f);          // pixdim[0] = qfac
  CHECK(value_at<std::int16_t>(bytes, 254) > 0);       // sform_code
  CHECK((value_at<std::uint8_t>(bytes, 123) & 7) == 2);  // xyzt_units: mm
  // srow = direction * spacing and origin, for the file's voxel order, which is the in-memory one.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      CHECK(value_at<float>(bytes, 280 + 16 * r + 4 * c) ==
            Approx(img.grid.direction[3 * r + c] * img.grid.spacing[c]).margin(1e-6));
    CHECK(value_at<float>(bytes, 280 + 16 * r + 12) == Approx(img.grid.origin[r]).margin(1e-5));
  }
  const auto vox = static_cast<std::size_t>(value_at<float>(bytes, 108));
  CHECK(value_at<float>(bytes, vox + 4 * 1) == 1.0f);     // voxel (1,0,0)
  CHECK(value_at<float>(bytes, vox + 4 * 5) == 10.0f);    // voxel (0,1,0)
  CHECK(value_at<float>(bytes, vox + 4 * 20) == 100.0f);  // voxel (0,0,1)
}

TEST_CASE("a displacement field is written as vector NIfTI with LPS components and read back", "[io][nifti]") {
  TempDir dir;
  Grid g = test_image(false).grid;
  Field field(g);
  for (std::int64_t v = 0; v < g.voxel_count(); ++v)
    for (int c = 0; c < 3; ++c) field.data[3 * v + c] = static_cast<float>(0.5 * v + 100 * c + 1);
  io_registry().writer_for("field", dir / "u.nii")->write(field, dir / "u.nii");
  const std::string bytes = read_text(dir / "u.nii");
  CHECK(value_at<std::int16_t>(bytes, 40) == 5);    // dim[0]
  CHECK(value_at<std::int16_t>(bytes, 50) == 3);    // dim[5]: components
  CHECK(value_at<std::int16_t>(bytes, 68) == 1007);  // intent vector
  const auto vox = static_cast<std::size_t>(value_at<float>(bytes, 108));
  const auto n = static_cast<std::size_t>(g.voxel_count());
  // Component volumes one after the other; x and y negated (ITK's LPS), z as is.
  CHECK(value_at<float>(bytes, vox + 4 * 7) == -field.data[3 * 7]);
  CHECK(value_at<float>(bytes, vox + 4 * (n + 7)) == -field.data[3 * 7 + 1]);
  CHECK(value_at<float>(bytes, vox + 4 * (2 * n + 7)) == field.data[3 * 7 + 2]);
  auto back = std::dynamic_pointer_cast<const Field>(io_registry().reader_for("field", dir / "u.nii")->read(dir / "u.nii", {}));
  CHECK(back->grid.same_geometry(g, 1e-5));
  CHECK(back->data == field.data);
}

TEST_CASE("a vector NIfTI written by ITK is read as a field in RAS", "[io][nifti]") {
  TempDir dir;
  write_vector_fixture(dir / "v.nii");
  auto f = std::dynamic_pointer_cast<const Field>(io_registry().reader_for("field", dir / "v.nii")->read(dir / "v.nii", {}));
  REQUIRE(f->grid.dims == std::array<std::int64_t, 3>{2, 2, 2});
  // nibabel: data[1,0,0,0,:] = [1, 101, 201], data[0,1,1,0,:] = [6, 106, 206] (LPS).
  CHECK(f->data[3 * 1 + 0] == -1.0f);
  CHECK(f->data[3 * 1 + 1] == -101.0f);
  CHECK(f->data[3 * 1 + 2] == 201.0f);
  CHECK(f->data[3 * 6 + 2] == 206.0f);
}

TEST_CASE("NIfTI reading names the file and the problem", "[io][nifti][errors]") {
  TempDir dir;
  const FileReader* image = io_registry().reader_for("image", dir / "x.nii");
  const FileReader* field = io_registry().reader_for("field", dir / "x.nii");
  auto message = [](const FileReader* r, const fs::path& p, const ReadOptions& o = {}) {
    try {
      r->read(p, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto missing = dir / "missing.nii.gz";
  CHECK(message(image, missing) == "cannot open '" + missing.string() + "': no such file");

  write_text(dir / "text.nii", "this is not a NIfTI file, just some text that is long enough to fill a header ...");
  CHECK_THAT(message(image, dir / "text.nii"), Contains("text.nii' is not a readable NIfTI file"));

  write_qform_qfac_fixture(dir / "short.nii", 10);
  CHECK(message(image, dir / "short.nii") ==
        "'" + (dir / "short.nii").string() + "' is truncated: 110 bytes of voxel data after vox_offset 352, expected 120");

  Grid big;
  big.dims = {40, 40, 40};
  Image noisy(big);
  for (std::size_t v = 0; v < noisy.data.size(); ++v) noisy.data[v] = static_cast<float>((v * 2654435761u) % 1000);
  io_registry().writer_for("image", dir / "cut.nii.gz")->write(noisy, dir / "cut.nii.gz");
  fs::resize_file(dir / "cut.nii.gz", fs::file_size(dir / "cut.nii.gz") / 2);
  CHECK(message(image, dir / "cut.nii.gz") ==
        "'" + (dir / "cut.nii.gz").string() + "' is truncated: its voxel data ends before the 256000 bytes its header implies");

  write_dim_fixture(dir / "4d.nii", {4, 2, 2, 2, 3, 1, 1, 1});
  CHECK(message(image, dir / "4d.nii") ==
        "'" + (dir / "4d.nii").string() + "' is 4D (3 time points) but a 3D volume is required");
  write_dim_fixture(dir / "6d.nii", {6, 2, 2, 2, 1, 1, 2, 1});
  CHECK(message(image, dir / "6d.nii") ==
        "'" + (dir / "6d.nii").string() + "' has an unsupported dimension (dim = [6 2 2 2 1 1 2 1])");

  write_vector_fixture(dir / "v.nii");
  CHECK(message(image, dir / "v.nii") == "'" + (dir / "v.nii").string() + "' holds 3 components per voxel, not a scalar image");
  write_method1_fixture(dir / "s.nii");
  CHECK(message(field, dir / "s.nii") ==
        "'" + (dir / "s.nii").string() + "' holds 1 component(s) per voxel; a displacement field needs 3");
  try {
    image->read(dir / "s.nii", {{"scael", "2"}});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "unknown read option 'scael' for '" + (dir / "s.nii").string() + "'");
    CHECK(e.help() == "did you mean 'scale'?");
  }
  CHECK(message(image, dir / "s.nii", {{"units", "km"}}) == "unknown units 'km' for '" + (dir / "s.nii").string() + "'");
}

TEST_CASE("a 2D NIfTI is read as a one-slice volume and written back", "[io][nifti]") {
  TempDir dir;
  write_dim_fixture(dir / "flat.nii", {2, 4, 3, 1, 1, 1, 1, 1});
  auto img = read_image(dir / "flat.nii");
  CHECK(img->grid.dims == std::array<std::int64_t, 3>{4, 3, 1});
  Image slice = test_image(false);
  slice.grid.dims[2] = 1;
  slice.data.resize(20);
  io_registry().writer_for("image", dir / "slice.nii")->write(slice, dir / "slice.nii");
  auto back = read_image(dir / "slice.nii");
  CHECK(back->grid.same_geometry(slice.grid, 1e-5));
  CHECK(back->data == slice.data);
}
