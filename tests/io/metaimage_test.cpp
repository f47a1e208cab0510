// Tests of nodes/io/metaimage: ITK's LPS geometry, round trips, cross-format world positions, errors.
#include <catch2/catch.hpp>

#include <cmath>

#include "framework/error.h"
#include "io_test_util.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

ValuePtr read(const std::string& type, const fs::path& path, const ReadOptions& options = {}) {
  const FileReader* reader = io_registry().reader_for(type, path);
  REQUIRE(reader);
  return reader->read(path, options);
}

void write(const Value& value, const fs::path& path) {
  const FileWriter* writer = io_registry().writer_for(std::string(value.type_name()), path);
  REQUIRE(writer);
  writer->write(value, path);
}

// A non-symmetric rotation (so that a transposed TransformMatrix would be caught), values 3i - j + 7k.
Image rotated_image() {
  Grid g;
  g.dims = {4, 3, 5};
  g.spacing = {0.8, 1.25, 2.0};
  g.origin = {11.0, -7.5, 3.25};
  const double a = 0.4, b = -0.25;  // rotation about z by a, then about x by b
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  g.direction = {ca, -sa, 0, cb * sa, cb * ca, -sb, sb * sa, sb * ca, cb};
  Image img(g);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) img.data[g.index(i, j, k)] = static_cast<float>(3 * i - j + 7 * k);
  return img;
}

std::string header_line(const std::string& header, const std::string& key) {
  auto at = header.find(key + " = ");
  if (at == std::string::npos) return "";
  auto end = header.find('\n', at);
  return header.substr(at + key.size() + 3, end - at - key.size() - 3);
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream s(text);
  double v;
  while (s >> v) out.push_back(v);
  return out;
}

std::string error_of(const std::string& type, const fs::path& path) {
  try {
    read(type, path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a MetaImage header written by ITK is read as LPS and converted to RAS", "[io][metaimage]") {
  TempDir dir;
  // ITK: physical point = Offset + D * (spacing .* index) in LPS, D's column c listed at
  // TransformMatrix[3c .. 3c+2]. Here axis 0 points to +y (LPS), axis 1 to -x, axis 2 to +z.
  write_text(dir / "itk.mhd",
             "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
             "CompressedData = False\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 10 20 30\n"
             "CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = 2 3 4\n"
             "DimSize = 3 2 2\nElementType = MET_SHORT\nElementDataFile = itk.raw\n");
  std::vector<std::int16_t> raw(12);
  for (int v = 0; v < 12; ++v) raw[v] = static_cast<std::int16_t>(v - 4);
  write_text(dir / "itk.raw", bytes_of(raw));
  auto img = std::dynamic_pointer_cast<const Image>(read("image", dir / "itk.mhd"));
  REQUIRE(img->grid.dims == std::array<std::int64_t, 3>{3, 2, 2});
  CHECK(img->at(2, 1, 1) == 11 - 4);
  // Voxel (2,1,1): LPS = (10,20,30) + 2*2*(0,1,0) + 1*3*(-1,0,0) + 1*4*(0,0,1) = (7, 24, 34);
  // RAS = (-7, -24, 34).
  auto w = img->grid.to_world({2, 1, 1});
  CHECK(w[0] == Approx(-7));
  CHECK(w[1] == Approx(-24));
  CHECK(w[2] == Approx(34));
}

TEST_CASE("a MetaImage is written with ITK's LPS offset and TransformMatrix", "[io][metaimage]") {
  TempDir dir;
  Image img = rotated_image();
  write(img, dir / "r.mha");
  std::string text = read_text(dir / "r.mha");
  std::string header = text.substr(0, text.find("ElementDataFile"));
  auto offset = numbers(header_line(header, "Offset"));
  REQUIRE(offset.size() == 3);
  CHECK(offset[0] == Approx(-11.0));
  CHECK(offset[1] == Approx(7.5));
  CHECK(offset[2] == Approx(3.25));
  auto tm = numbers(header_line(header, "TransformMatrix"));
  REQUIRE(tm.size() == 9);
  const double flip[3] = {-1, -1, 1};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) CHECK(tm[3 * c + r] == Approx(flip[r] * img.grid.direction[3 * r + c]).margin(1e-12));
  CHECK(numbers(header_line(header, "ElementSpacing")) == std::vector<double>{0.8, 1.25, 2.0});
  CHECK(header_line(header, "ElementType") == "MET_FLOAT");
}

TEST_CASE("MetaImage round trips keep geometry and values, as .mha and as .mhd + .raw", "[io][metaimage]") {
  TempDir dir;
  Image img = rotated_image();
  for (const char* name : {"r.mha", "r.mhd"}) {
    INFO(name);
    write(img, dir / name);
    auto back = std::dynamic_pointer_cast<const Image>(read("image", dir / name));
    CHECK(back->grid.same_geometry(img.grid, 1e-9));
    CHECK(back->data == img.data);
  }
  CHECK(header_line(read_text(dir / "r.mhd"), "ElementDataFile") == "r.raw");
  CHECK(fs::file_size(dir / "r.raw") == 4 * 3 * 5 * sizeof(float));
  CHECK(dir.files() == std::vector<std::string>{"r.mha", "r.mhd", "r.raw"});  // no temporary files left
}

TEST_CASE("writing to the other image format keeps every voxel's world position", "[io][metaimage][nifti]") {
  TempDir dir;
  Image img = rotated_image();
  write(img, dir / "a.nii.gz");
  auto nii = std::dynamic_pointer_cast<const Image>(read("image", dir / "a.nii.gz"));
  write(*nii, dir / "b.mha");
  auto mha = std::dynamic_pointer_cast<const Image>(read("image", dir / "b.mha"));
  write(*mha, dir / "c.nii");
  auto back = std::dynamic_pointer_cast<const Image>(read("image", dir / "c.nii"));
  for (const auto* other : {nii.get(), mha.get(), back.get()}) {
    CHECK(other->data == img.data);
    for (int k = 0; k < 5; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) {
          auto p = img.grid.to_world({double(i), double(j), double(k)});
          auto q = other->grid.to_world({double(i), double(j), double(k)});
          for (int d = 0; d < 3; ++d) CHECK(q[d] == Approx(p[d]).margin(1e-4));
        }
  }
}

TEST_CASE("a displacement field is written as a 3-component MetaImage with LPS components", "[io][metaimage]") {
  TempDir dir;
  Field field(rotated_image().grid);
  for (std::size_t i = 0; i < field.data.size(); ++i) field.data[i] = static_cast<float>(0.25 * i - 3);
  write(field, dir / "u.mhd");
  std::string header = read_text(dir / "u.mhd");
  CHECK(header_line(header, "ElementNumberOfChannels") == "3");
  std::string raw = read_text(dir / "u.raw");
  REQUIRE(raw.size() == field.data.size() * sizeof(float));
  for (std::size_t v : {0, 5, 59}) {  // interleaved per voxel; x and y negated
    CHECK(value_at<float>(raw, 4 * (3 * v + 0)) == -field.data[3 * v + 0]);
    CHECK(value_at<float>(raw, 4 * (3 * v + 1)) == -field.data[3 * v + 1]);
    CHECK(value_at<float>(raw, 4 * (3 * v + 2)) == field.data[3 * v + 2]);
  }
  auto back = std::dynamic_pointer_cast<const Field>(read("field", dir / "u.mhd"));
  CHECK(back->grid.same_geometry(field.grid, 1e-9));
  CHECK(back->data == field.data);
  write(field, dir / "u.mha");
  CHECK(std::dynamic_pointer_cast<const Field>(read("field", dir / "u.mha"))->data == field.data);
}

TEST_CASE("MetaImage reading names the file and the problem", "[io][metaimage][errors]") {
  TempDir dir;
  CHECK(error_of("image", dir / "none.mha") == "cannot open '" + (dir / "none.mha").string() + "': no such file");

  write_text(dir / "junk.mha", "this is not a header\n");
  {
    CaptureStderr err;  // nothing but our error: MetaIO used to print its own complaints first
    CHECK(error_of("image", dir / "junk.mha") ==
          "'" + (dir / "junk.mha").string() + "':1: not a 'Key = Value' header line: 'this is not a header'");
    CHECK(err.text().empty());
  }

  const std::string head = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                           "ElementSpacing = 1 1 1\nDimSize = 4 4 4\nElementType = MET_FLOAT\n";
  write_text(dir / "lost.mhd", head + "ElementDataFile = lost.raw\n");
  CHECK(error_of("image", dir / "lost.mhd") == "cannot open '" + (dir / "lost.raw").string() +
                                                   "', the data file named by '" + (dir / "lost.mhd").string() +
                                                   "': no such file");

  write_text(dir / "short.mhd", head + "ElementDataFile = short.raw\n");
  write_text(dir / "short.raw", std::string(100, '\0'));
  CHECK(error_of("image", dir / "short.mhd") == "'" + (dir / "short.raw").string() + "' is truncated: 100 bytes of voxel data, expected 256");

  write_text(dir / "short.mha", head + "ElementDataFile = LOCAL\n" + std::string(100, '\0'));
  CHECK(error_of("image", dir / "short.mha") == "'" + (dir / "short.mha").string() + "' is truncated: 100 bytes of voxel data, expected 256");

  Image img = rotated_image();
  write(img, dir / "cut.mha");
  fs::resize_file(dir / "cut.mha", fs::file_size(dir / "cut.mha") - 40);
  CHECK_THAT(error_of("image", dir / "cut.mha"), Contains("cut.mha' is truncated: "));

  write_text(dir / "t.mha", "ObjectType = Image\nNDims = 4\nBinaryData = True\nElementSpacing = 1 1 1 1\n"
                            "DimSize = 2 2 2 3\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" +
                                std::string(4 * 24, '\0'));
  CHECK(error_of("image", dir / "t.mha") == "'" + (dir / "t.mha").string() + "' is 4D (3 time points) but a 3D volume is required");

  write_text(dir / "five.mha", "ObjectType = Image\nNDims = 5\nBinaryData = True\nElementSpacing = 1 1 1 1 1\n"
                               "DimSize = 2 2 2 1 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" +
                                   std::string(4 * 16, '\0'));
  CHECK(error_of("image", dir / "five.mha") == "'" + (dir / "five.mha").string() + "' has an unsupported dimension (NDims = 5)");

  Field field(rotated_image().grid);
  write(field, dir / "u.mha");
  CHECK(error_of("image", dir / "u.mha") == "'" + (dir / "u.mha").string() + "' holds 3 components per voxel, not a scalar image");
}

TEST_CASE("a 2D MetaImage is read as a one-slice volume", "[io][metaimage]") {
  TempDir dir;
  write_text(dir / "flat.mha", "ObjectType = Image\nNDims = 2\nBinaryData = True\nTransformMatrix = 0 1 1 0\nOffset = 5 6\n"
                               "ElementSpacing = 2 3\nDimSize = 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
                                   std::string("\x01\x02\x03\x04\x05\x06", 6));
  auto img = std::dynamic_pointer_cast<const Image>(read("image", dir / "flat.mha"));
  REQUIRE(img->grid.dims == std::array<std::int64_t, 3>{3, 2, 1});
  CHECK(img->at(2, 1, 0) == 6);
  // LPS (5, 6) + 2 * 2 * (0, 1) + 1 * 3 * (1, 0) = (8, 10) -> RAS (-8, -10, 0).
  auto w = img->grid.to_world({2, 1, 0});
  CHECK(w[0] == Approx(-8));
  CHECK(w[1] == Approx(-10));
  CHECK(w[2] == Approx(0));
}
