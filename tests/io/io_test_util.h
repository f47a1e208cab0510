// Helpers for the file-format tests: temporary folders, shared data, stderr capture, raw NIfTI headers.
#pragma once
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "framework/registry.h"
#include "nodes/io/register_io.h"
#include "nodes/types/register_types.h"

namespace mf::test {

namespace fs = std::filesystem;

/// A fresh folder under the system temp folder, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "mf_test_io_XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }
  /// Names of the files in the folder, sorted.
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  fs::path path_;
};

inline fs::path shared_data() { return fs::path(MF_SHARED_DATA); }
inline bool have_shared_data() { return fs::is_directory(shared_data() / "mesh") && fs::is_directory(shared_data() / "mr"); }

/// The registry with the value types and the file formats.
inline const Registry& io_registry() {
  static Registry registry;  // built in place: the native readers refer to it
  static const bool filled = [] {
    register_types(registry);
    register_io_formats(registry);
    return true;
  }();
  (void)filled;
  return registry;
}

inline void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Collects what is written to std::cerr while alive.
class CaptureStderr {
 public:
  CaptureStderr() : old_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~CaptureStderr() { std::cerr.rdbuf(old_); }
  std::string text() const { return buffer_.str(); }

 private:
  std::ostringstream buffer_;
  std::streambuf* old_;
};

/// A context that collects what readers and writers log (their warnings), one line each.
class CaptureLog final : public Context {
 public:
  void log(std::string_view message) const override { text_ += std::string(message) + "\n"; }
  std::string text() const { return text_; }

 private:
  mutable std::string text_;
};

/// A NIfTI-1 header written field by field (the 348-byte layout of nifti1.h), so that tests can make
/// files whose geometry VTK did not produce.
struct NiftiHeader {
  std::array<std::int16_t, 8> dim{3, 1, 1, 1, 1, 1, 1, 1};
  std::array<float, 8> pixdim{1, 1, 1, 1, 1, 1, 1, 1};
  std::int16_t datatype = 16;  // DT_FLOAT32
  std::int16_t bitpix = 32;
  std::int16_t intent_code = 0;
  float scl_slope = 0, scl_inter = 0;
  std::uint8_t xyzt_units = 2;  // mm
  std::int16_t qform_code = 0, sform_code = 0;
  float quatern[3] = {0, 0, 0};
  float qoffset[3] = {0, 0, 0};
  float srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  /// Header, 4 empty extension bytes, then `data` (raw voxel bytes).
  void write(const fs::path& path, const std::string& data) const {
    std::string h(352, '\0');
    auto put = [&h](std::size_t at, const auto& v) { std::memcpy(&h[at], &v, sizeof v); };
    put(0, std::int32_t{348});
    for (int i = 0; i < 8; ++i) put(40 + 2 * i, dim[i]);
    put(68, intent_code);
    put(70, datatype);
    put(72, bitpix);
    for (int i = 0; i < 8; ++i) put(76 + 4 * i, pixdim[i]);
    put(108, 352.0f);
    put(112, scl_slope);
    put(116, scl_inter);
    put(123, xyzt_units);
    put(252, qform_code);
    put(254, sform_code);
    for (int i = 0; i < 3; ++i) put(256 + 4 * i, quatern[i]);
    for (int i = 0; i < 3; ++i) put(268 + 4 * i, qoffset[i]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) put(280 + 16 * r + 4 * c, srow[r][c]);
    std::memcpy(&h[344], "n+1\0", 4);
    std::ofstream out(path, std::ios::binary);
    out << h << data;
  }
};

/// Reads a little-endian value at a byte offset of an uncompressed file.
template <class T>
T value_at(const std::string& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

/// Raw bytes of a vector of trivially copyable values.
template <class T>
std::string bytes_of(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

}  // namespace mf::test
