// Tests of nodes/io/metaimage_header: malformed MetaImage headers are refused with file:line before
// anything is allocated, data files stay in the header's folder, and nothing is printed.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <zlib.h>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "io_test_util.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

const std::string kHead = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";

struct Outcome {
  std::string what, help, printed;
};

// Reads as an image, catching the error and whatever was printed to std::cerr meanwhile.
Outcome outcome(const fs::path& path, const ReadOptions& options = {}) {
  CaptureStderr err;
  Outcome out{"no error", "", ""};
  try {
    io_registry().reader_for("image", path)->read(path, options);
  } catch (const Error& e) {
    out.what = e.what(), out.help = e.help();
  }
  out.printed = err.text();
  return out;
}

std::string error_of(const fs::path& path, const ReadOptions& options = {}) {
  const Outcome o = outcome(path, options);
  CHECK(o.printed.empty());
  return o.what;
}

std::shared_ptr<const Image> read_image(const fs::path& path, const ReadOptions& options = {}) {
  return std::dynamic_pointer_cast<const Image>(io_registry().reader_for("image", path)->read(path, options));
}

std::string quoted(const fs::path& p) { return std::string("'") + p.string() + "'"; }

// A 2x2x2 MET_UCHAR header with its data after it, `lines` in place of the default size lines.
std::string mha(const std::string& lines, const std::string& data = std::string(8, '\x05')) {
  return kHead + lines + "ElementDataFile = LOCAL\n" + data;
}

// The same MetaImage with its LOCAL voxel data zlib-compressed (our writer stores it uncompressed).
std::string zlib_compressed(std::string mha) {
  const std::string marker = "ElementDataFile = LOCAL\n";
  const auto at = mha.find(marker) + marker.size();
  const std::string raw = mha.substr(at);
  std::string packed(compressBound(raw.size()), '\0');
  uLongf size = packed.size();
  REQUIRE(compress2(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(raw.data()), raw.size(), 6) == Z_OK);
  packed.resize(size);
  std::string head = mha.substr(0, at);
  head.replace(head.find("CompressedData = False"), 22, "CompressedData = True");
  return head + packed;
}

}  // namespace

TEST_CASE("MetaImage NDims values MetaIO loops on are refused", "[io][metaimage][hardening]") {
  TempDir dir;
  const auto path = dir / "n.mha";
  for (const char* ndims : {"-1", "0", "4294967296", "99999999999999999999"}) {
    INFO(ndims);
    write_text(path, "ObjectType = Image\nNDims = " + std::string(ndims) +
                         "\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(8, '\0'));
    CHECK(error_of(path) == quoted(path) + " has an unsupported dimension (NDims = " + ndims + ")");
  }
  write_text(path, "NDims = three\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  CHECK(error_of(path) == quoted(path) + ":1: NDims = 'three' is not a whole number");
  write_text(path, "DimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  CHECK(error_of(path) == quoted(path) + " has no NDims line");
}

TEST_CASE("MetaImage sizes, types and channels are checked before anything is allocated", "[io][metaimage][hardening]") {
  TempDir dir;
  const auto path = dir / "s.mha";
  write_text(path, mha("DimSize = 2 2\nElementType = MET_UCHAR\n"));
  CHECK(error_of(path) == quoted(path) + ":5: DimSize has 2 values, but NDims = 3 needs 3");
  write_text(path, mha("DimSize = 2 2 x\nElementType = MET_UCHAR\n"));
  CHECK(error_of(path) == quoted(path) + ":5: DimSize = '2 2 x' is not a whole number");
  write_text(path, mha("DimSize = 2 -2 2\nElementType = MET_UCHAR\n"));
  CHECK(error_of(path) == quoted(path) + " has a corrupt header (DimSize 1 = -2)");

  write_text(path, mha("DimSize = 2000000 2000000 2000000\nElementType = MET_FLOAT\n"));
  const Outcome huge = outcome(path);
  CHECK_THAT(huge.what, Contains(quoted(path) + " (header: 2000000 x 2000000 x 2000000 voxels, 1 component of 4 bytes, "
                                                "read into float32) needs "));
  CHECK_THAT(huge.help, Contains("--max-memory"));

  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_UCHAR\nElementNumberOfChannels = 100000\n"));
  CHECK(error_of(path) == quoted(path) + " has ElementNumberOfChannels = 100000; morphflow reads 1 to 16 channels");
  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_UCHAR\nElementNumberOfChannels = 0\n"));
  CHECK(error_of(path) == quoted(path) + " has ElementNumberOfChannels = 0; morphflow reads 1 to 16 channels");
  {
    struct Limit {
      Limit() { set_max_memory(1000); }
      ~Limit() { set_max_memory(0); }
    } limit;
    write_text(path, mha("DimSize = 10 10 10\nElementType = MET_UCHAR\nElementNumberOfChannels = 3\n"));
    CHECK(error_of(path) == quoted(path) + " (header: 10 x 10 x 10 voxels, 3 components of 1 byte, read into float32) "
                                           "needs 14.6 KiB of memory, more than the limit of 1000 B");
  }

  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_FOO\n"));
  CHECK(error_of(path) == quoted(path) + " has an unsupported ElementType 'MET_FOO'");
  write_text(path, mha("DimSize = 2 2 2\n"));
  CHECK(error_of(path) == quoted(path) + " has no ElementType line");
}

TEST_CASE("MetaImage header lines that do not parse are named by file and line", "[io][metaimage][hardening]") {
  TempDir dir;
  const auto path = dir / "g.mha";
  write_text(path, mha("DimSize = 2 2 2\n\x01\x02garbage\nElementType = MET_UCHAR\n"));
  CHECK(error_of(path) == quoted(path) + ":6: not a 'Key = Value' header line: '\\x01\\x02garbage'");
  write_text(path, mha("DimSize = 2 2 2\nNDims = 3\nElementType = MET_UCHAR\n"));
  CHECK(error_of(path) == quoted(path) + ":6: NDims is given twice (also on line 2)");
  write_text(path, "ObjectType = Image\nNDims = 3\nBinaryData = maybe\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                   "ElementDataFile = LOCAL\n" + std::string(8, '\0'));
  CHECK(error_of(path) == quoted(path) + ":3: BinaryData = 'maybe' is not True or False");
  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_UCHAR\nElementSpacing = 1 nan 1\n"));
  CHECK(error_of(path) == quoted(path) + ":7: ElementSpacing value 'nan' is not a finite number");
  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_UCHAR\nTransformMatrix = 1 0 0 0 1 0\n"));
  CHECK(error_of(path) == quoted(path) + ":7: TransformMatrix has 6 values, but NDims = 3 needs 9");
  write_text(path, mha("DimSize = 2 2 2\nElementType = MET_UCHAR\nHeaderSize = -7\n"));
  CHECK(error_of(path) == quoted(path) + ":7: HeaderSize = -7 is out of range (-1 to 9223372036854775807)");
  write_text(path, kHead + "DimSize = 2 2 2\nElementType = MET_UCHAR\n");
  CHECK(error_of(path) == quoted(path) + " has no ElementDataFile line");
  write_text(path, std::string(2 << 20, '\x7f'));
  CHECK(error_of(path) == quoted(path) + " has no ElementDataFile line in its first MiB, so it is not a MetaImage header");
  write_text(path, "ObjectType = Tube\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  CHECK(error_of(path) == quoted(path) + " holds a MetaIO object of type 'Tube', not an image");
}

TEST_CASE("a MetaImage's data file must be a regular file inside the header's folder", "[io][metaimage][hardening]") {
  TempDir dir;
  fs::create_directories(dir / "scan" / "sub");
  fs::create_directories(dir / "store");
  const std::string raw(8, '\x07');
  write_text(dir / "outside.raw", raw);
  write_text(dir / "store" / "annexed.raw", raw);
  write_text(dir / "scan" / "sub" / "in.raw", raw);
  auto header = [&](const std::string& name, const std::string& data_file) {
    write_text(dir / "scan" / name, kHead + "DimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = " + data_file + "\n");
    return dir / "scan" / name;
  };
  const std::string help = "keep the data file in the header's folder or below it, or let this input read outside it "
                           "with the input option allow_outside_data: true";

  const auto passwd = header("passwd.mhd", "../../../../etc/passwd");
  Outcome o = outcome(passwd);
  CHECK(o.what == quoted(passwd) + " names a data file outside its folder: ElementDataFile = ../../../../etc/passwd "
                                   "('..' climbs out of the header's folder)");
  CHECK(o.help == help);
  const auto zero = header("zero.mhd", "/dev/zero");
  CHECK(error_of(zero) == quoted(zero) + " names a data file outside its folder: ElementDataFile = /dev/zero (it is an "
                                         "absolute path)");
  const ReadOptions allow{{"allow_outside_data", "true"}};
  CHECK(error_of(zero, allow) == "cannot read '/dev/zero', the data file named by " + quoted(zero) +
                                     ": it is not a regular file (a device, pipe or socket)");
  const auto folder = header("folder.mhd", "sub");
  CHECK(error_of(folder) == "cannot read " + quoted(dir / "scan" / "sub") + ", the data file named by " + quoted(folder) +
                                ": it is a folder, not a file");
  const auto climb = header("climb.mhd", "sub/../../outside.raw");
  CHECK_THAT(error_of(climb), Contains("('..' climbs out of the header's folder)"));
  CHECK(read_image(climb, allow)->data == std::vector<float>(8, 7.0f));
  CHECK(error_of(climb, {{"allow_outside_data", "yes"}}) == "read option allow_outside_data = 'yes' for " + quoted(climb) +
                                                               " is neither true nor false");

  // Inside the folder, also by way of '..' that stays inside, and through a symbolic link (git-annex).
  CHECK(read_image(header("in.mhd", "sub/in.raw"))->data == std::vector<float>(8, 7.0f));
  CHECK(read_image(header("dots.mhd", "sub/../sub/in.raw"))->data == std::vector<float>(8, 7.0f));
  REQUIRE(symlink("../store/annexed.raw", (dir / "scan" / "linked.raw").c_str()) == 0);
  CHECK(read_image(header("linked.mhd", "linked.raw"))->data == std::vector<float>(8, 7.0f));

  const auto list = header("list.mhd", "LIST");
  CHECK(error_of(list) == quoted(list) + " keeps its voxel data in several files (ElementDataFile = LIST), which "
                                         "morphflow does not read");
  const auto pattern = header("pattern.mhd", "slice%03d.raw 1 2 1");
  CHECK_THAT(error_of(pattern), Contains("keeps its voxel data in several files (ElementDataFile = slice%03d.raw 1 2 1)"));
}

TEST_CASE("compressed MetaImage data is inflated only up to its header's size", "[io][metaimage][hardening]") {
  TempDir dir;
  Grid g;
  g.dims = {8, 8, 8};
  Image img(g);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<float>(i % 97);
  io_registry().writer_for("image", dir / "c.mha")->write(img, dir / "c.mha");
  const std::string text = zlib_compressed(read_text(dir / "c.mha"));
  auto with = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    write_text(dir / name, t);
    return dir / name;
  };
  // The header says 4 slices of the 8 stored: the first 4 are read, the rest is not inflated.
  auto half = read_image(with("half.mha", "DimSize = 8 8 8", "DimSize = 8 8 4"));
  CHECK(std::equal(half->data.begin(), half->data.end(), img.data.begin()));
  const auto more = with("more.mha", "DimSize = 8 8 8", "DimSize = 8 8 9");
  CHECK(error_of(more) == quoted(more) + " is truncated: its compressed data holds 2048 bytes of voxel data, expected 2304");
  struct Limit {  // past the memory check: the compressed data's length must refuse it
    Limit() { set_max_memory(std::uint64_t{1} << 40); }
    ~Limit() { set_max_memory(0); }
  } limit;
  // 108 GB: allocating it first would fail with bad_alloc, not name the problem.
  const auto huge = with("huge.mha", "DimSize = 8 8 8", "DimSize = 3000 3000 3000");
  CHECK_THAT(error_of(huge), Contains(quoted(huge) + " is truncated or its header is corrupt: ") &&
                                 Contains(" bytes of compressed data cannot hold the 108000000000 bytes of voxel data "
                                          "its header implies"));
  std::string damaged = text;
  const auto data_at = damaged.find("ElementDataFile = LOCAL\n") + 24;
  for (std::size_t i = data_at + 20; i < damaged.size() - 8; i += 7) damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
  write_text(dir / "damaged.mha", damaged);
  CHECK_THAT(error_of(dir / "damaged.mha"), Contains("cannot read the voxel data of " + quoted(dir / "damaged.mha") +
                                                     ": the compressed data is corrupt (zlib: "));
}

TEST_CASE("MetaImages with big-endian, text, offset and trailing data are read as ITK reads them",
          "[io][metaimage][hardening]") {
  TempDir dir;
  const std::string shorts("\x00\x01\x01\x00\xff\xfe\x00\x00", 8);  // big-endian 1, 256, -2, 0
  write_text(dir / "be.mha", "NDims = 2\nDimSize = 2 2\nElementType = MET_SHORT\nElementByteOrderMSB = True\n"
                             "ElementDataFile = LOCAL\n" + shorts);
  CHECK(read_image(dir / "be.mha")->data == std::vector<float>{1, 256, -2, 0});
  write_text(dir / "text.mhd", "NDims = 2\nDimSize = 2 2\nElementType = MET_FLOAT\nBinaryData = False\n"
                               "ElementDataFile = text.dat\n");
  write_text(dir / "text.dat", "1.5 -2\n3e2 4\n");
  CHECK(read_image(dir / "text.mhd")->data == std::vector<float>{1.5f, -2, 300, 4});
  write_text(dir / "text.dat", "1.5 -2\n3e2\n");
  CHECK(error_of(dir / "text.mhd") == quoted(dir / "text.dat") + " holds 3 text values of voxel data, expected 4");
  write_text(dir / "skip.mhd", "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nHeaderSize = 3\nElementDataFile = skip.raw\n");
  write_text(dir / "skip.raw", std::string("xyz\x01\x02\x03\x04", 7));
  CHECK(read_image(dir / "skip.mhd")->data == std::vector<float>{1, 2, 3, 4});
  write_text(dir / "end.mhd", "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = skip.raw\n");
  CHECK(read_image(dir / "end.mhd")->data == std::vector<float>{1, 2, 3, 4});
  write_text(dir / "tail.mha", "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\r\n" +
                                   std::string("\x01\x02\x03\x04 trailing bytes", 20));
  CHECK(read_image(dir / "tail.mha")->data == std::vector<float>{1, 2, 3, 4});
}
