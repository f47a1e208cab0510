#include "nodes/io/nifti_header.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace {

constexpr int kHeader1 = 348, kHeader2 = 540;  // sizeof_hdr of NIfTI-1 and NIfTI-2
constexpr std::int64_t kVtkIndexLimit = 2147483647;  // VTK's reader indexes voxels and row bytes with int

struct Datatype {
  int code;
  const char* name;
  int bitpix;
  int bytes;       // of one stored component
  int components;  // per voxel before dim[5]
  bool readable;   // by VTK's reader
};

// nifti1.h's codes; VTK's reader maps all but the last three (and walks off its table for unknown ones).
constexpr Datatype kDatatypes[] = {
    {2, "uint8", 8, 1, 1, true},          {4, "int16", 16, 2, 1, true},      {8, "int32", 32, 4, 1, true},
    {16, "float32", 32, 4, 1, true},      {32, "complex64", 64, 4, 2, true}, {64, "float64", 64, 8, 1, true},
    {128, "rgb24", 24, 1, 3, true},       {256, "int8", 8, 1, 1, true},      {512, "uint16", 16, 2, 1, true},
    {768, "uint32", 32, 4, 1, true},      {1024, "int64", 64, 8, 1, true},   {1280, "uint64", 64, 8, 1, true},
    {1792, "complex128", 128, 8, 2, true}, {2304, "rgba32", 32, 1, 4, true}, {1, "binary", 1, 0, 1, false},
    {1536, "float128", 128, 16, 1, false}, {2048, "complex256", 256, 16, 2, false},
};

const Datatype* find_datatype(int code) {
  for (const auto& t : kDatatypes)
    if (t.code == code) return &t;
  return nullptr;
}

std::string readable_codes() {
  std::string s;
  for (const auto& t : kDatatypes)
    if (t.readable) s += (s.empty() ? "" : ", ") + std::to_string(t.code) + " " + t.name;
  return s;
}

std::string number_text(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

class GzFile {
 public:
  explicit GzFile(const std::filesystem::path& path) : file_(gzopen(path.c_str(), "rb")) {}
  ~GzFile() {
    if (file_) gzclose(file_);
  }
  GzFile(const GzFile&) = delete;
  GzFile& operator=(const GzFile&) = delete;
  gzFile get() const { return file_; }
  std::string message() const {
    int code = 0;
    const char* text = gzerror(file_, &code);
    return code == Z_ERRNO ? std::strerror(errno) : (text ? text : "unknown error");
  }

 private:
  gzFile file_;
};

// The header's bytes; values in the file's byte order (`swap`: not the machine's).
struct RawHeader {
  unsigned char bytes[kHeader2] = {};
  bool swap = false;

  template <class T>
  T get(std::size_t at) const {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, bytes + at, sizeof raw);
    if (swap) std::reverse(raw, raw + sizeof raw);
    T v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }
  bool has(std::size_t at, const char* text, std::size_t n) const { return std::memcmp(bytes + at, text, n) == 0; }
};

Error not_nifti(const std::string& name, const std::string& why) {
  return Error("'" + name + "' is not a readable NIfTI file: " + why, "check that the file is a complete .nii or .nii.gz");
}

// Reads sizeof_hdr and the rest of the header; returns its size (348 or 540).
int read_raw(GzFile& file, const std::string& name, RawHeader& h) {
  const int got = gzread(file.get(), h.bytes, kHeader1);
  if (got < 0) throw not_nifti(name, "its gzip stream is corrupt (" + file.message() + ")");
  if (got < 4) throw not_nifti(name, "it holds only " + std::to_string(got) + " bytes");
  std::int32_t size;
  std::memcpy(&size, h.bytes, 4);
  if (size != kHeader1 && size != kHeader2) {
    h.swap = true;
    size = h.get<std::int32_t>(0);
    if (size != kHeader1 && size != kHeader2) {
      h.swap = false;
      throw not_nifti(name, "sizeof_hdr is " + std::to_string(h.get<std::int32_t>(0)) +
                                ", not 348 (NIfTI-1) or 540 (NIfTI-2)");
    }
  }
  int total = got;
  if (got == kHeader1 && size == kHeader2) {
    const int more = gzread(file.get(), h.bytes + kHeader1, kHeader2 - kHeader1);
    if (more < 0) throw not_nifti(name, "its gzip stream is corrupt (" + file.message() + ")");
    total += more;
  }
  if (total < size)
    throw not_nifti(name, "its header is incomplete (" + std::to_string(total) + " of " + std::to_string(size) + " bytes)");
  return size;
}

void check_magic(const RawHeader& h, int size, const std::string& name) {
  const std::size_t at = size == kHeader1 ? 344 : 4;
  const char version = size == kHeader1 ? '1' : '2';
  const char single[4] = {'n', '+', version, '\0'}, pair[4] = {'n', 'i', version, '\0'};
  if (h.has(at, pair, 4))
    throw Error("'" + name + "' is the header of a .hdr/.img pair (magic 'ni" + version + "'), not a single-file NIfTI",
                "morphflow reads .nii and .nii.gz; join the pair first, e.g. fslchfiletype NIFTI_GZ file.hdr");
  if (!h.has(at, single, 4))
    throw not_nifti(name, std::string("it has no NIfTI-") + version + " magic at byte " + std::to_string(at) +
                              (size == kHeader1 ? " (an Analyze 7.5 header?)" : ""));
  if (size == kHeader2 && !h.has(8, "\r\n\032\n", 4))
    throw not_nifti(name, "its NIfTI-2 magic is damaged (was the file copied as text, converting line ends?)");
}

std::string dims_text(const std::array<std::int64_t, 8>& dim) {
  std::string s = "[";
  for (int i = 0; i <= 7; ++i) s += (i ? " " : "") + std::to_string(dim[i]);
  return s + "]";
}

// morphflow reads 2D and 3D volumes, optionally with components in dim[5].
void check_dims(std::array<std::int64_t, 8>& dim, const std::string& name) {
  const auto ndim = dim[0];
  if (ndim < 1 || ndim > 7)
    throw Error("'" + name + "' has a corrupt NIfTI header (dim[0] = " + std::to_string(ndim) + ")",
                "the file is damaged or not NIfTI; export it again");
  for (int i = 1; i <= ndim; ++i)
    if (dim[i] < 1)
      throw Error("'" + name + "' has a corrupt NIfTI header (dim = " + dims_text(dim) + ")",
                  "the file is damaged; export it again");
  if (ndim > 5)
    throw Error("'" + name + "' has an unsupported dimension (dim = " + dims_text(dim) + ")",
                "morphflow reads 2D and 3D volumes, optionally with components in dim[5]");
  if (ndim >= 4 && dim[4] > 1)
    throw Error("'" + name + "' is 4D (" + std::to_string(dim[4]) + " time points) but a 3D volume is required",
                "extract one volume first, e.g. fslroi in.nii.gz out.nii.gz 0 1");
  for (auto i = ndim + 1; i <= 7; ++i) dim[i] = 1;  // unused dimensions, whatever they hold
}

const Datatype& check_datatype(int code, int bitpix, const std::string& name) {
  const Datatype* t = find_datatype(code);
  if (!t)
    throw Error("'" + name + "' has an unknown NIfTI datatype " + std::to_string(code),
                "the header is corrupt (the codes are " + readable_codes() + "); export the file again");
  if (!t->readable)
    throw Error("'" + name + "' has an unsupported voxel type (datatype " + std::to_string(code) + ", " + t->name + ")",
                "convert it to an integer or float32 type, e.g. fslmaths in.nii.gz out.nii.gz -odt float");
  if (bitpix != t->bitpix)
    throw Error("'" + name + "' has a corrupt NIfTI header: bitpix = " + std::to_string(bitpix) + " does not match datatype " +
                    std::to_string(code) + " (" + t->name + ", " + std::to_string(t->bitpix) + " bits)",
                "the header is damaged; if the datatype is right, save the image again with a tool that sets bitpix "
                "from it (e.g. nibabel)");
  return *t;
}

std::uint64_t check_vox_offset(double vox_offset, int size, const std::string& name) {
  if (!(vox_offset >= size) || vox_offset != std::floor(vox_offset) || vox_offset > 9.0e15)
    throw Error("'" + name + "' has a corrupt NIfTI header: vox_offset = " + number_text(vox_offset) +
                    " (the voxel data must start at a whole byte after the " + std::to_string(size) + "-byte header)",
                "the header is damaged; export the file again");
  return static_cast<std::uint64_t>(vox_offset);
}

void check_length(const NiftiLayout& layout, const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return;  // gzopen read it; its length is only a cross-check
  std::uint64_t end = 0;
  const bool overflow = __builtin_add_overflow(layout.vox_offset, layout.data_bytes, &end);
  if (!layout.compressed) {
    if (overflow || size < end)
      throw Error("'" + name + "' is truncated: " + std::to_string(size - std::min(size, layout.vox_offset)) +
                      " bytes of voxel data after vox_offset " + std::to_string(layout.vox_offset) + ", expected " +
                      std::to_string(layout.data_bytes),
                  "the file is incomplete; copy or download it again");
  } else if (overflow || end / kMaxDeflateRatio > size) {
    // Checked before VTK allocates the volume: no gzip stream of this length can hold it.
    throw Error("'" + name + "' is truncated or its header is corrupt: " + std::to_string(size) +
                    " bytes of gzip data cannot hold the " + (overflow ? std::string("more than 2^64") : std::to_string(end)) +
                    " bytes its header implies",
                "the file is incomplete or damaged; copy or download it again");
  }
}

}  // namespace

NiftiLayout read_nifti_header(const std::filesystem::path& path) {
  require_file(path);
  const std::string name = path.string();
  GzFile file(path);
  if (!file.get()) throw Error("cannot open '" + name + "': " + std::strerror(errno), "check that the file is readable");
  RawHeader h;
  const int size = read_raw(file, name, h);
  check_magic(h, size, name);

  NiftiLayout layout;
  layout.version = size == kHeader1 ? 1 : 2;
  layout.compressed = gzdirect(file.get()) == 0;
  std::array<std::int64_t, 8> dim{};
  int datatype, bitpix;
  double vox_offset;
  if (layout.version == 1) {
    for (int i = 0; i < 8; ++i) dim[i] = h.get<std::int16_t>(40 + 2 * i);
    datatype = h.get<std::int16_t>(70);
    bitpix = h.get<std::int16_t>(72);
    vox_offset = h.get<float>(108);
  } else {
    for (int i = 0; i < 8; ++i) dim[i] = h.get<std::int64_t>(16 + 8 * i);
    datatype = h.get<std::int16_t>(12);
    bitpix = h.get<std::int16_t>(14);
    vox_offset = static_cast<double>(h.get<std::int64_t>(168));
  }
  check_dims(dim, name);
  const Datatype& type = check_datatype(datatype, bitpix, name);
  layout.dims = {dim[1], dim[2], dim[3]};
  layout.bytes_per_value = type.bytes;
  if (dim[5] > kMaxComponents / type.components)
    throw Error("'" + name + "' has " + std::to_string(dim[5]) + (type.components > 1 ? " x " + std::to_string(type.components) : "") +
                    " components per voxel (dim[5] = " + std::to_string(dim[5]) + ", datatype " + type.name +
                    "), more than the " + std::to_string(kMaxComponents) + " morphflow reads",
                "morphflow reads scalar images and 3-component fields; extract the components you need first");
  layout.components = dim[5] * type.components;
  for (int i = 1; i <= 3; ++i)
    if (dim[i] > kVtkIndexLimit || (i == 1 && dim[1] * layout.components * type.bytes > kVtkIndexLimit))
      throw Error("'" + name + "' has dim[" + std::to_string(i) + "] = " + std::to_string(dim[i]) +
                      ", more voxels along one axis than the NIfTI reader can index",
                  "the header is corrupt, or the image must be cut into smaller pieces first");
  require_volume_memory(path, layout.dims, layout.components, type.bytes);
  // Fits: require_volume_memory checked this product times more than the stored size.
  layout.data_bytes = *checked_product({static_cast<std::uint64_t>(dim[1]), static_cast<std::uint64_t>(dim[2]),
                                        static_cast<std::uint64_t>(dim[3]), static_cast<std::uint64_t>(layout.components),
                                        static_cast<std::uint64_t>(type.bytes)});
  layout.vox_offset = check_vox_offset(vox_offset, size, name);
  check_length(layout, path);
  return layout;
}

}  // namespace mf::nodes::io
