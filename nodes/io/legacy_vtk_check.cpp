#include "nodes/io/legacy_vtk_check.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/text_lines.h"

namespace mf::nodes::io {

namespace {

using u64 = std::uint64_t;
const char* const kCorrupt = "the file is truncated or corrupt; export it again";
constexpr std::int64_t kPolyhedron = 42;  // VTK_POLYHEDRON

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// The file as VTK's istream reads it, counting lines.
class Cursor {
 public:
  explicit Cursor(const std::filesystem::path& path) : in_(path, std::ios::binary), left_(std::filesystem::file_size(path)) {}

  /// Bytes not yet read.
  u64 left() const { return left_; }
  /// The line of the next byte (1-based).
  int line() const { return line_; }

  bool get(char& c) {
    if (!peek(c)) return false;
    ++at_;
    --left_;
    if (c == '\n') ++line_;
    return true;
  }

  /// VTK's `stream >> string`: blanks skipped, then up to the next blank (kept to 256 characters). `line`
  /// receives the token's line.
  bool token(std::string& out, int* line = nullptr) {
    if (pending_) {
      out = std::move(*pending_);
      pending_.reset();
      if (line) *line = pending_line_;
      return true;
    }
    char c;
    do
      if (!get(c)) return false;
    while (is_blank(c));
    if (line) *line = line_;
    out.assign(1, c);
    while (peek(c) && !is_blank(c)) {
      get(c);
      if (out.size() < 256) out += c;
    }
    return true;
  }

  /// Gives a token back (one at most), for looking ahead.
  void unread(std::string token, int line) {
    pending_ = std::move(token);
    pending_line_ = line;
  }

  /// VTK's getline(buffer, 256): the rest of a keyword line, before binary data.
  void rest_of_line() {
    char c;
    for (int i = 0; i < 255 && get(c) && c != '\n'; ++i) {}
  }

  /// A whole line without its end; false at the end of the file.
  bool text_line(std::string& out) {
    out.clear();
    char c;
    if (!peek(c)) return false;
    while (get(c) && c != '\n')
      if (out.size() < 256) out += c;
    if (!out.empty() && out.back() == '\r') out.pop_back();
    return true;
  }

  /// Skips n bytes (they must be there).
  void skip(u64 n) {
    while (n > 0) {
      char c;
      if (!peek(c)) return;
      const auto take = static_cast<std::size_t>(std::min<u64>(n, buffer_.size() - at_));
      line_ += static_cast<int>(std::count(buffer_.begin() + static_cast<std::ptrdiff_t>(at_),
                                           buffer_.begin() + static_cast<std::ptrdiff_t>(at_ + take), '\n'));
      at_ += take;
      left_ -= take;
      n -= take;
    }
  }

  /// The next n bytes (they must be there).
  void bytes(unsigned char* out, std::size_t n) {
    char c;
    for (std::size_t i = 0; i < n && get(c); ++i) out[i] = static_cast<unsigned char>(c);
  }

 private:
  bool peek(char& c) {
    if (at_ == buffer_.size()) {
      buffer_.resize(1 << 16);
      in_.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
      buffer_.resize(static_cast<std::size_t>(in_.gcount()));
      at_ = 0;
      if (buffer_.empty()) return false;
    }
    c = buffer_[at_];
    return true;
  }

  std::ifstream in_;
  std::vector<char> buffer_;
  std::size_t at_ = 0;
  u64 left_;
  int line_ = 1;
  std::optional<std::string> pending_;
  int pending_line_ = 0;
};

struct ValueType {
  int file_bytes;    // in a BINARY file (big-endian); 0 for bits
  int memory_bytes;  // what VTK allocates per value
};

// VTK 9.1's legacy type names, matched by prefix in VTK's order; nullopt for strings, variants and names
// VTK does not know (left to VTK).
std::optional<ValueType> value_type(const std::string& name) {
  const std::string t = to_lower(name);
  auto is = [&](const char* prefix) { return t.rfind(prefix, 0) == 0; };
  if (is("bit")) return ValueType{0, 1};
  if (t == "char" || t == "signed_char" || is("unsigned_char")) return ValueType{1, 1};
  if (is("short") || is("unsigned_short")) return ValueType{2, 2};
  if (is("vtkidtype")) return ValueType{4, 12};  // written as int32, read through an int buffer into 64-bit ids
  if (is("int") || is("unsigned_int")) return ValueType{4, 4};
  if (is("long") || is("unsigned_long")) return ValueType{static_cast<int>(sizeof(long)), static_cast<int>(sizeof(long))};
  if (is("vtktypeint64") || is("vtktypeuint64")) return ValueType{8, 8};
  if (is("float")) return ValueType{4, 4};
  if (is("double")) return ValueType{8, 8};
  return std::nullopt;
}

class Scanner {
 public:
  explicit Scanner(const std::filesystem::path& path) : path_(path), in_(path) {}
  void run();

 private:
  const std::filesystem::path& path_;
  Cursor in_;
  bool binary_ = false;
  int major_version_ = 0;
  std::optional<std::pair<u64, int>> cells_, types_;
  u64 points_ = 0;  // cell counts of CELLS and CELL_TYPES, and their lines

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw Error(path_.string() + ":" + std::to_string(line) + ": " + what, kCorrupt);
  }
  void need_memory(std::optional<u64> values, int bytes_per_value, int line, const std::string& what) const {
    std::string who = "'";  // built in steps: GCC 12 warns falsely (-Wrestrict) about "'" + std::string&&
    who += path_.string() + "' (line " + std::to_string(line) + ": " + what + ")";
    require_memory(values ? checked_product({*values, static_cast<u64>(bytes_per_value)}) : std::nullopt, who);
  }
  u64 count(const std::string& what, int line);
  std::int64_t integer(int file_bytes, bool is_signed, const std::string& what, int line);
  void check_room(u64 values, int file_bytes, const std::string& what, int line);
  bool data(const std::string& what, int line, const std::string& type, u64 tuples, u64 components);
  void metadata();
  bool cells(int line);
  void legacy_cells(int line);
  bool offset_cells(int line);
  void cell_types(int line);
  void field(int line);
  bool attributes(u64 n);
};

// A count after a keyword, as VTK reads it into a vtkIdType.
u64 Scanner::count(const std::string& what, int line) {
  std::string t;
  if (!in_.token(t)) fail(line, "the file ends in the middle of " + what);
  u64 v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || v > INT64_MAX)
    fail(line, what + ": '" + t.substr(0, 40) + "' is not a count (a whole number >= 0)");
  return v;
}

// One integer of a cell list or of the cell types: big-endian in a BINARY file, a number token in ASCII.
std::int64_t Scanner::integer(int file_bytes, bool is_signed, const std::string& what, int line) {
  if (binary_) {
    unsigned char b[8] = {};
    in_.bytes(b, static_cast<std::size_t>(file_bytes));
    u64 v = 0;
    for (int i = 0; i < file_bytes; ++i) v = v << 8 | b[i];
    if (is_signed && file_bytes < 8 && (v >> (8 * file_bytes - 1)))
      v |= ~u64{0} << (8 * file_bytes);
    return static_cast<std::int64_t>(v);
  }
  std::string t;
  int at = line;
  if (!in_.token(t, &at)) fail(line, "the file ends in the middle of " + what);
  std::int64_t v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || (file_bytes == 4 && (v < INT32_MIN || v > INT32_MAX)))
    fail(at, what + ": '" + t.substr(0, 40) + "' is not a whole number" + (file_bytes == 4 ? " that fits in 32 bits" : ""));
  return v;
}

// A section of `values` numbers must fit in what is left of the file: exactly in BINARY, at least a digit
// and a blank each in ASCII. Consumes the rest of the keyword line in a BINARY file, as VTK does.
void Scanner::check_room(u64 values, int file_bytes, const std::string& what, int line) {
  if (binary_) {
    in_.rest_of_line();
    const auto bytes = file_bytes ? checked_product({values, static_cast<u64>(file_bytes)}) : std::optional<u64>((values + 7) / 8);
    if (!bytes || *bytes > in_.left())
      fail(line, what + " needs " + (bytes ? std::to_string(*bytes) : std::string("more than 2^64")) + " bytes, but only " +
                     std::to_string(in_.left()) + " are left in the file");
  } else if (values > in_.left() / 2 + 1) {
    fail(line, what + " needs " + std::to_string(values) + " numbers, but only " + std::to_string(in_.left()) +
                   " bytes are left in the file");
  }
}

// Skips an array of tuples x components values of `type` after checking its size; false for a type whose
// size is not fixed (the check stops there).
bool Scanner::data(const std::string& what, int line, const std::string& type, u64 tuples, u64 components) {
  const auto t = value_type(type);
  if (!t) return false;
  const auto values = checked_product({tuples, components});
  need_memory(values, t->memory_bytes, line, what);
  if (*values == 0) {
    metadata();
    return true;
  }
  check_room(*values, t->file_bytes, what, line);
  if (binary_) {
    in_.skip(t->file_bytes ? *values * static_cast<u64>(t->file_bytes) : (*values + 7) / 8);
  } else {
    // Every value must be a number: VTK's operator>> stops at the first word that is not and then reads
    // the following sections from a failed stream (a null-pointer write in ReadCellsLegacy, found by fuzzing).
    std::string token;
    for (u64 i = 0; i < *values; ++i) {
      if (!in_.token(token))
        fail(line, "the file ends after " + std::to_string(i) + " of the " + std::to_string(*values) + " numbers of " + what);
      char* end = nullptr;
      std::strtod(token.c_str(), &end);
      if (token.empty() || end != token.c_str() + token.size())
        fail(line, what + ": value " + std::to_string(i + 1) + " of " + std::to_string(*values) + " is '" + token.substr(0, 40) +
                       "', not a number");
    }
  }
  metadata();
  return true;
}

// An array may be followed by METADATA lines up to an empty line.
void Scanner::metadata() {
  std::string t;
  int line = 0;
  if (!in_.token(t, &line)) return;
  if (to_lower(t).rfind("metadata", 0) != 0) return in_.unread(std::move(t), line);
  std::string text;
  in_.text_line(text);
  while (in_.text_line(text) && !trim(text).empty()) {}
}

bool Scanner::cells(int line) {
  if (major_version_ >= 5) return offset_cells(line);
  legacy_cells(line);
  return true;
}

// Before 5.0: "CELLS n size", then per cell its node count and node ids, size numbers in all.
void Scanner::legacy_cells(int line) {
  const u64 n = count("CELLS", line), size = count("CELLS", line);
  const std::string what = "CELLS " + std::to_string(n) + " " + std::to_string(size);
  // An int buffer, 64-bit ids and VTK's cell array of about the same.
  need_memory(size, 20, line, what);
  check_room(size, 4, what, line);
  u64 used = 0;
  for (u64 c = 0; c < n; ++c) {
    if (used == size) fail(line, what + ": cell " + std::to_string(c + 1) + " starts after the " + std::to_string(size) + " numbers");
    const std::int64_t nodes = integer(4, true, what, line);
    ++used;
    if (nodes < 0 || static_cast<u64>(nodes) > size - used)
      fail(line, what + ": cell " + std::to_string(c + 1) + " has " + std::to_string(nodes) + " nodes, but " +
                     std::to_string(size - used) + " numbers are left in the list");
    for (std::int64_t i = 0; i < nodes; ++i) integer(4, true, what, line);
    used += static_cast<u64>(nodes);
  }
  if (used != size)
    fail(line, what + ": the " + std::to_string(n) + " cells hold " + std::to_string(used) + " numbers, not " + std::to_string(size));
  cells_ = {{n, line}};
}

// From 5.0: "CELLS offsets connectivity", then OFFSETS (rising from 0 to the connectivity's length) and
// CONNECTIVITY arrays.
bool Scanner::offset_cells(int line) {
  const u64 n_offsets = count("CELLS", line), n_connectivity = count("CELLS", line);
  const std::string what = "CELLS " + std::to_string(n_offsets) + " " + std::to_string(n_connectivity);
  if (n_offsets == 0) {  // VTK reads nothing more
    cells_ = {{0, line}};
    return true;
  }
  std::string keyword, type;
  int at = line;
  if (!in_.token(keyword, &at) || to_lower(keyword) != "offsets" || !in_.token(type))
    fail(at, what + " is not followed by OFFSETS and a type");
  const auto t = value_type(type);
  if (!t || t->file_bytes == 0) return false;
  const std::string offsets = "OFFSETS " + type + " of " + what;
  need_memory(n_offsets, t->memory_bytes, at, offsets);
  check_room(n_offsets, t->file_bytes, offsets, at);
  const bool is_signed = to_lower(type).rfind("unsigned", 0) != 0 && to_lower(type).rfind("vtktypeuint", 0) != 0;
  std::int64_t previous = 0;
  for (u64 i = 0; i < n_offsets; ++i) {
    const std::int64_t v = integer(t->file_bytes, is_signed, offsets, at);
    if ((i == 0 && v != 0) || v < previous)
      fail(at, offsets + ": offset " + std::to_string(i + 1) + " is " + std::to_string(v) +
                   (i == 0 ? ", not 0" : ", below the one before (" + std::to_string(previous) + ")"));
    previous = v;
  }
  if (static_cast<u64>(previous) != n_connectivity)
    fail(at, offsets + ": the last offset is " + std::to_string(previous) + ", not the connectivity's length " +
                 std::to_string(n_connectivity));
  metadata();
  if (!in_.token(keyword, &at) || to_lower(keyword) != "connectivity" || !in_.token(type))
    fail(at, what + ": OFFSETS is not followed by CONNECTIVITY and a type");
  if (!data("CONNECTIVITY " + type + " of " + what, at, type, n_connectivity, 1)) return false;
  cells_ = {{n_offsets - 1, line}};
  return true;
}

void Scanner::cell_types(int line) {
  const u64 n = count("CELL_TYPES", line);
  const std::string what = "CELL_TYPES " + std::to_string(n);
  need_memory(n, 4, line, what);
  check_room(n, 4, what, line);
  for (u64 c = 0; c < n; ++c)
    if (integer(4, true, what, line) == kPolyhedron)
      fail(line, what + ": cell " + std::to_string(c + 1) + " is a VTK polyhedron (type 42), which morphflow does not support");
  types_ = {{n, line}};
}

// "FIELD name n", then n arrays "name components tuples type" with their values.
void Scanner::field(int line) {
  std::string name;
  if (!in_.token(name)) fail(line, "the file ends in the middle of FIELD");
  const u64 arrays = count("FIELD " + name, line);
  // Each array needs at least a name, two counts and a type.
  if (arrays > in_.left() / 8 + 1)
    fail(line, "FIELD " + name + " " + std::to_string(arrays) + " lists more arrays than the " + std::to_string(in_.left()) +
                   " bytes left in the file can hold");
  for (u64 i = 0; i < arrays; ++i) {
    std::string array, type;
    int at = line;
    if (!in_.token(array, &at)) fail(line, "the file ends after " + std::to_string(i) + " of the arrays of FIELD " + name);
    if (array == "NULL_ARRAY") continue;
    const u64 components = count("field array " + array, at), tuples = count("field array " + array, at);
    if (!in_.token(type)) fail(at, "the file ends in the middle of field array " + array);
    const std::string what = "field array " + array + " " + std::to_string(components) + " " + std::to_string(tuples) + " " + type;
    // VTK's ReadFieldData gives up on such an array with a null result that the unstructured grid reader
    // then dereferences (a dataset-level FIELD, found by fuzz_legacy_vtk): refuse it here.
    if (!data(what, at, type, tuples, components))
      fail(at, "FIELD " + name + ": " + what + ": '" + type.substr(0, 40) + "' is not a VTK data type (float, double, int, ...)");
  }
}

// POINT_DATA / CELL_DATA sections of n tuples, until a keyword VTK does not know there.
bool Scanner::attributes(u64 n) {
  std::string key;
  int line = 0;
  while (in_.token(key, &line)) {
    const std::string k = to_lower(key);
    auto is = [&](const char* prefix) { return k.rfind(prefix, 0) == 0; };
    std::string name, type, word;
    auto header = [&](std::string& out) {
      if (!in_.token(out)) fail(line, "the file ends in the middle of " + key);
    };
    if (is("point_data") || is("cell_data")) {
      n = count(key, line);
    } else if (is("scalars")) {
      header(name), header(type), header(word);
      u64 components = 1;
      if (to_lower(word) != "lookup_table") {
        auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), components);
        if (ec != std::errc() || components < 1) return false;  // VTK reports it
        header(word);
      }
      header(word);  // the table's name
      if (!data("SCALARS " + name + " " + type, line, type, n, components)) return false;
    } else if (is("vectors") || is("normals") || is("tensors")) {
      header(name), header(type);
      const u64 components = is("tensors6") ? 6 : is("tensors") ? 9 : 3;
      if (!data(to_upper(key) + " " + name + " " + type, line, type, n, components)) return false;
    } else if (is("texture_coordinates")) {
      header(name);
      const u64 dim = count("TEXTURE_COORDINATES " + name, line);
      header(type);
      if (!data("TEXTURE_COORDINATES " + name + " " + type, line, type, n, dim)) return false;
    } else if (is("global_ids") || is("pedigree_ids") || is("edge_flags")) {
      header(name), header(type);
      if (!data(to_upper(key) + " " + name + " " + type, line, type, n, 1)) return false;
    } else if (is("color_scalars")) {
      header(name);
      const u64 values = count("COLOR_SCALARS " + name, line);
      if (!data("COLOR_SCALARS " + name, line, binary_ ? "unsigned_char" : "float", n, values)) return false;
    } else if (is("lookup_table")) {
      header(name);
      const u64 size = count("LOOKUP_TABLE " + name, line);
      if (!data("LOOKUP_TABLE " + name, line, binary_ ? "unsigned_char" : "float", size, 4)) return false;
    } else if (is("field")) {
      field(line);
    } else {
      return false;
    }
  }
  return true;
}

void Scanner::run() {
  std::string text;
  in_.text_line(text);
  if (text.rfind("# vtk DataFile Version", 0) != 0) return;  // read_legacy_vtk says what it is
  if (std::sscanf(text.c_str() + 22, "%d", &major_version_) != 1) major_version_ = 0;
  in_.text_line(text);  // the title
  std::string word;
  if (!in_.token(word)) return;
  binary_ = to_lower(word).rfind("binary", 0) == 0;
  if (!in_.token(word) || to_lower(word).rfind("dataset", 0) != 0 || !in_.token(word) ||
      to_lower(word).rfind("unstructured_grid", 0) != 0)
    return;
  int line = 0;
  bool seen_points = false;
  while (in_.token(word, &line)) {
    const std::string k = to_lower(word);
    if (k.rfind("field", 0) == 0) {
      field(line);
    } else if (k.rfind("points", 0) == 0) {
      const u64 n = count("POINTS", line);
      points_ = n;
      seen_points = true;
      std::string type;
      if (!in_.token(type)) fail(line, "the file ends in the middle of POINTS");
      if (!data("POINTS " + std::to_string(n) + " " + type, line, type, n, 3)) break;
    } else if (k.rfind("cell_types", 0) == 0) {
      cell_types(line);
    } else if (k.rfind("cells", 0) == 0) {
      if (!cells(line)) break;
    } else if (k.rfind("cell_data", 0) == 0 || k.rfind("point_data", 0) == 0) {
      attributes(count(word, line));
      break;
    } else {
      // VTK skips an unknown word and may then read CELLS into a grid without points (a null read in
      // ReadMeshSimple, found by fuzz_legacy_vtk): before POINTS only FIELD, CELLS and CELL_TYPES belong.
      if (!seen_points)
        fail(line, "'" + word.substr(0, 40) + "' where the unstructured grid's POINTS section was expected");
      break;
    }
  }
  // VTK dereferences the cell arrays of an unstructured grid with points without checking them (a null
  // read in ReadMeshSimple when a file has POINTS but no CELLS, found by fuzz_legacy_vtk).
  if (points_ > 0 && (!cells_ || !types_))
    fail(line, std::string("the unstructured grid has no ") + (!cells_ ? "CELLS" : "CELL_TYPES") +
                   " section before its point or cell data");
  // VTK takes one type per cell from CELL_TYPES and reads past its end when there are fewer.
  if (cells_ && types_ && cells_->first != types_->first)
    fail(types_->second, "CELL_TYPES " + std::to_string(types_->first) + " does not match the " + std::to_string(cells_->first) +
                             " cells of CELLS (line " + std::to_string(cells_->second) + ")");
}

}  // namespace

void check_legacy_vtk(const std::filesystem::path& path) { Scanner(path).run(); }

}  // namespace mf::nodes::io
