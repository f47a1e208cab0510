// Tests of nodes/io/nifti_header: malformed NIfTI-1 and -2 headers (either byte order, plain and gzip)
// are refused with a message before VTK sees them or anything sized by them is allocated.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "io_test_util.h"
#include "nodes/types/image.h"

using namespace mf;
using namespace mf::test;
using Catch::Matchers::Contains;

namespace {

// A NIfTI header built byte by byte in either layout and byte order, pixdim 2 3 4, no qform or sform.
struct Header {
  int version = 1;
  bool big_endian = false;
  std::array<std::int64_t, 8> dim{3, 2, 2, 2, 1, 1, 1, 1};
  int datatype = 16;  // float32
  int bitpix = 32;
  double vox_offset = -1;  // -1: just after the header and its 4 extension bytes
  int sizeof_hdr = 0;      // 0: the version's

  template <class T>
  void put(std::string& h, std::size_t at, T v) const {
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof v);
    if (big_endian) std::reverse(raw, raw + sizeof raw);
    std::memcpy(&h[at], raw, sizeof raw);
  }

  std::string bytes() const {
    const int size = sizeof_hdr ? sizeof_hdr : (version == 1 ? 348 : 540);
    const int hsize = version == 1 ? 348 : 540;
    std::string h(hsize + 4, '\0');
    put(h, 0, std::int32_t{size});
    const double offset = vox_offset < 0 ? hsize + 4 : vox_offset;
    if (version == 1) {
      for (int i = 0; i < 8; ++i) put(h, 40 + 2 * i, static_cast<std::int16_t>(dim[i]));
      put(h, 70, static_cast<std::int16_t>(datatype));
      put(h, 72, static_cast<std::int16_t>(bitpix));
      const float pixdim[8] = {1, 2, 3, 4, 1, 1, 1, 1};
      for (int i = 0; i < 8; ++i) put(h, 76 + 4 * i, pixdim[i]);
      put(h, 108, static_cast<float>(offset));
      h[123] = 2;  // mm
      std::memcpy(&h[344], "n+1\0", 4);
    } else {
      std::memcpy(&h[4], "n+2\0\r\n\032\n", 8);
      put(h, 12, static_cast<std::int16_t>(datatype));
      put(h, 14, static_cast<std::int16_t>(bitpix));
      for (int i = 0; i < 8; ++i) put(h, 16 + 8 * i, dim[i]);
      const double pixdim[8] = {1, 2, 3, 4, 1, 1, 1, 1};
      for (int i = 0; i < 8; ++i) put(h, 104 + 8 * i, pixdim[i]);
      put(h, 168, static_cast<std::int64_t>(offset));
      put(h, 500, std::int32_t{2});  // mm
    }
    return h;
  }

  /// Float32 values in the header's byte order.
  std::string floats(const std::vector<float>& values) const {
    std::string out(4 * values.size(), '\0');
    for (std::size_t i = 0; i < values.size(); ++i) put(out, 4 * i, values[i]);
    return out;
  }
};

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// A valid gzip file of stored (uncompressed) deflate blocks: the tests need the framing, not compression.
std::string gzip(const std::string& data) {
  std::string out("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff", 10);
  auto le = [&out](std::uint32_t v, int n) {
    for (int i = 0; i < n; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, data.size() - pos);
    out += static_cast<char>(pos + n == data.size() ? 1 : 0);
    le(static_cast<std::uint32_t>(n), 2);
    le(static_cast<std::uint32_t>(~n & 0xffff), 2);
    out.append(data, pos, n);
    pos += n;
  } while (pos < data.size());
  le(crc32(data), 4);
  le(static_cast<std::uint32_t>(data.size()), 4);
  return out;
}

// The error's text; nothing may reach std::cerr meanwhile (VTK's complaints belong in the error).
std::string message_of(const fs::path& path) {
  CaptureStderr err;
  std::string what = "no error";
  try {
    io_registry().reader_for("image", path)->read(path, {});
  } catch (const Error& e) {
    what = e.what();
  }
  CHECK(err.text().empty());
  return what;
}

std::string help_of(const fs::path& path) {
  try {
    io_registry().reader_for("image", path)->read(path, {});
  } catch (const Error& e) {
    return e.help();
  }
  return "no error";
}

std::shared_ptr<const Image> read_image(const fs::path& path) {
  return std::dynamic_pointer_cast<const Image>(io_registry().reader_for("image", path)->read(path, {}));
}

// Sets the memory ceiling for one test.
struct MemoryLimit {
  explicit MemoryLimit(std::uint64_t bytes) { set_max_memory(bytes); }
  ~MemoryLimit() { set_max_memory(0); }
};

std::string quoted(const fs::path& p) { return std::string("'") + p.string() + "'"; }

}  // namespace

TEST_CASE("a NIfTI header whose dimensions multiply past 64 bits is refused before anything is allocated",
          "[io][nifti][hardening]") {
  TempDir dir;
  for (bool big : {false, true})
    for (const char* name : {"huge.nii", "huge.nii.gz"}) {
      INFO(name << (big ? " big-endian" : " little-endian"));
      Header h;
      h.version = 2;
      h.big_endian = big;
      h.dim = {3, 1 << 21, 1 << 21, 1 << 21, 1, 1, 1, 1};
      const std::string bytes = h.bytes() + std::string(64, '\0');
      write_text(dir / name, fs::path(name).extension() == ".gz" ? gzip(bytes) : bytes);
      const std::string m = message_of(dir / name);
      CHECK_THAT(m, Contains(quoted(dir / name) + " (header: 2097152 x 2097152 x 2097152 voxels, 1 component of 4 bytes, "
                                                   "read into float32) needs more than 16 EiB of memory"));
      CHECK_THAT(help_of(dir / name), Contains("--max-memory"));
    }
  Header h;  // NIfTI-1's int16 dims cannot overflow, but 32767^3 float32 is 128 TiB
  h.dim = {3, 32767, 32767, 32767, 1, 1, 1, 1};
  write_text(dir / "big1.nii", h.bytes());
  CHECK_THAT(message_of(dir / "big1.nii"), Contains("(header: 32767 x 32767 x 32767 voxels, 1 component of 4 bytes, "
                                                    "read into float32) needs 256.0 TiB of memory"));
}

TEST_CASE("the memory limit refuses a .nii.gz whose header asks for more, before it is decompressed",
          "[io][nifti][hardening]") {
  TempDir dir;
  Header h;
  h.dim = {3, 64, 64, 64, 1, 1, 1, 1};  // 1 MiB of float32, 2 MiB with the float copy
  write_text(dir / "bomb.nii.gz", gzip(h.bytes() + std::string(std::size_t{1} << 20, '\0')));
  {
    MemoryLimit limit(std::uint64_t{1} << 20);
    CHECK(message_of(dir / "bomb.nii.gz") == quoted(dir / "bomb.nii.gz") +
                                                 " (header: 64 x 64 x 64 voxels, 1 component of 4 bytes, read into "
                                                 "float32) needs 2.0 MiB of memory, more than the limit of 1.0 MiB");
  }
  CHECK(read_image(dir / "bomb.nii.gz")->grid.dims == std::array<std::int64_t, 3>{64, 64, 64});
}

TEST_CASE("a .nii.gz too short to hold what its header says is refused without allocating", "[io][nifti][hardening]") {
  TempDir dir;
  MemoryLimit limit(std::uint64_t{1} << 50);  // past the memory check: the file's length must refuse it
  Header h;
  h.dim = {3, 1024, 1024, 1024, 1, 1, 1, 1};
  write_text(dir / "short.nii.gz", gzip(h.bytes() + std::string(1000, '\0')));
  const auto size = fs::file_size(dir / "short.nii.gz");
  CHECK(message_of(dir / "short.nii.gz") == quoted(dir / "short.nii.gz") + " is truncated or its header is corrupt: " +
                                                 std::to_string(size) + " bytes of gzip data cannot hold the 4294967648 "
                                                 "bytes its header implies");
}

TEST_CASE("a short .nii.gz stream is truncated and a long one is read only up to its header's size",
          "[io][nifti][hardening]") {
  TempDir dir;
  Header h;
  h.dim = {3, 4, 4, 4, 1, 1, 1, 1};
  std::vector<float> values(64);
  for (int i = 0; i < 64; ++i) values[i] = static_cast<float>(i);
  const std::string data = h.floats(values);
  // A stream with 4 MiB of zeros after the voxels: read as the header says, the rest left alone.
  write_text(dir / "long.nii.gz", gzip(h.bytes() + data + std::string(std::size_t{4} << 20, '\0')));
  auto img = read_image(dir / "long.nii.gz");
  CHECK(img->data == values);
  write_text(dir / "long.nii", h.bytes() + data + std::string(1000, '\0'));
  CHECK(read_image(dir / "long.nii")->data == values);
  // Within deflate's ratio, so only decompressing finds that it is short.
  write_text(dir / "cut.nii.gz", gzip(h.bytes() + data.substr(0, 100)));
  CHECK(message_of(dir / "cut.nii.gz") ==
        quoted(dir / "cut.nii.gz") + " is truncated: its voxel data ends before the 256 bytes its header implies");
  write_text(dir / "cut.nii", h.bytes() + data.substr(0, 100));
  CHECK(message_of(dir / "cut.nii") ==
        quoted(dir / "cut.nii") + " is truncated: 100 bytes of voxel data after vox_offset 352, expected 256");
}

TEST_CASE("an unknown NIfTI datatype is refused before VTK reads the header", "[io][nifti][hardening]") {
  TempDir dir;
  for (int version : {1, 2})
    for (bool big : {false, true})
      for (const char* name : {"t.nii", "t.nii.gz"}) {
        INFO("NIfTI-" << version << (big ? " big-endian " : " little-endian ") << name);
        Header h;
        h.version = version;
        h.big_endian = big;
        h.datatype = 12345;
        const std::string bytes = h.bytes() + std::string(32, '\0');
        write_text(dir / name, fs::path(name).extension() == ".gz" ? gzip(bytes) : bytes);
        CHECK(message_of(dir / name) == quoted(dir / name) + " has an unknown NIfTI datatype 12345");
        CHECK_THAT(help_of(dir / name), Contains("2 uint8, 4 int16") && Contains("export the file again"));
      }
}

TEST_CASE("NIfTI datatype, bitpix, components and vox_offset are checked against each other", "[io][nifti][hardening]") {
  TempDir dir;
  const auto path = dir / "x.nii";
  Header h;
  h.bitpix = 16;
  write_text(path, h.bytes() + std::string(64, '\0'));
  CHECK(message_of(path) ==
        quoted(path) + " has a corrupt NIfTI header: bitpix = 16 does not match datatype 16 (float32, 32 bits)");

  h = Header{};
  h.datatype = 1536, h.bitpix = 128;
  write_text(path, h.bytes() + std::string(128, '\0'));
  CHECK(message_of(path) == quoted(path) + " has an unsupported voxel type (datatype 1536, float128)");

  h = Header{};
  h.dim = {5, 2, 2, 2, 1, 1000, 1, 1};
  write_text(path, h.bytes());
  CHECK(message_of(path) == quoted(path) + " has 1000 components per voxel (dim[5] = 1000, datatype float32), more "
                                           "than the 16 morphflow reads");

  h = Header{};
  h.version = 2;
  h.datatype = 2, h.bitpix = 8;
  h.dim = {3, std::int64_t{1} << 31, 1, 1, 1, 1, 1, 1};
  write_text(path, h.bytes());
  CHECK(message_of(path) ==
        quoted(path) + " has dim[1] = 2147483648, more voxels along one axis than the NIfTI reader can index");

  for (double offset : {0.0, 100.5, std::nan("")}) {
    h = Header{};
    h.vox_offset = offset;
    write_text(path, h.bytes() + std::string(64, '\0'));
    INFO(offset);
    CHECK_THAT(message_of(path), Contains(quoted(path) + " has a corrupt NIfTI header: vox_offset = ") &&
                                     Contains(" (the voxel data must start at a whole byte after the 348-byte header)"));
  }
  h = Header{};  // an sform whose x offset is NaN
  std::string bytes = h.bytes();
  h.put(bytes, 254, std::int16_t{1});
  for (int r = 0; r < 3; ++r) h.put(bytes, 280 + 16 * r + 4 * r, 1.0f);
  h.put(bytes, 292, std::numeric_limits<float>::quiet_NaN());
  write_text(path, bytes + std::string(32, '\0'));
  CHECK(message_of(path) == quoted(path) + " has an invalid origin (coordinate 0 is not a number)");

  h = Header{};
  h.version = 2;
  h.vox_offset = 0;
  write_text(path, h.bytes() + std::string(64, '\0'));
  CHECK(message_of(path) == quoted(path) + " has a corrupt NIfTI header: vox_offset = 0 (the voxel data must start at "
                                           "a whole byte after the 540-byte header)");
}

TEST_CASE("a NIfTI that is not one is named with the field that gave it away", "[io][nifti][hardening]") {
  TempDir dir;
  const auto path = dir / "x.nii";
  Header h;
  h.sizeof_hdr = 350;
  write_text(path, h.bytes());
  CHECK(message_of(path) == quoted(path) + " is not a readable NIfTI file: sizeof_hdr is 350, not 348 (NIfTI-1) or 540 (NIfTI-2)");

  std::string bytes = Header{}.bytes();
  write_text(path, bytes.substr(0, 200));
  CHECK(message_of(path) == quoted(path) + " is not a readable NIfTI file: its header is incomplete (200 of 348 bytes)");

  std::memcpy(&bytes[344], "ni1\0", 4);
  write_text(path, bytes);
  CHECK(message_of(path) == quoted(path) + " is the header of a .hdr/.img pair (magic 'ni1'), not a single-file NIfTI");
  std::memcpy(&bytes[344], "\0\0\0\0", 4);
  write_text(path, bytes);
  CHECK(message_of(path) == quoted(path) + " is not a readable NIfTI file: it has no NIfTI-1 magic at byte 344 (an "
                                           "Analyze 7.5 header?)");

  Header h2;
  h2.version = 2;
  bytes = h2.bytes();
  bytes[8] = '\n';  // \r\n became \n\n
  write_text(path, bytes);
  CHECK_THAT(message_of(path), Contains("its NIfTI-2 magic is damaged"));

  write_text(dir / "bad.nii.gz", std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff", 10) + std::string(400, '\x7f'));
  CHECK_THAT(message_of(dir / "bad.nii.gz"),
             Contains(quoted(dir / "bad.nii.gz") + " is not a readable NIfTI file: its gzip stream is corrupt ("));
}

TEST_CASE("NIfTI-2 and big-endian NIfTI files are read with their values and pixdim", "[io][nifti][hardening]") {
  TempDir dir;
  std::vector<float> values(12);
  for (int i = 0; i < 12; ++i) values[i] = 0.5f * static_cast<float>(i) - 1;
  for (int version : {1, 2})
    for (bool big : {false, true})
      for (const char* name : {"v.nii", "v.nii.gz"}) {
        INFO("NIfTI-" << version << (big ? " big-endian " : " little-endian ") << name);
        Header h;
        h.version = version;
        h.big_endian = big;
        h.dim = {3, 3, 2, 2, 1, 1, 1, 1};
        const std::string bytes = h.bytes() + h.floats(values);
        write_text(dir / name, fs::path(name).extension() == ".gz" ? gzip(bytes) : bytes);
        auto img = read_image(dir / name);
        REQUIRE(img->grid.dims == std::array<std::int64_t, 3>{3, 2, 2});
        CHECK(img->data == values);
        auto w = img->grid.to_world({2, 1, 1});  // NIfTI method 1: pixdim .* ijk
        CHECK(w[0] == Approx(4));
        CHECK(w[1] == Approx(3));
        CHECK(w[2] == Approx(4));
      }
}
