#include "nodes/io/vtk_xml_check.h"

#include <vtkDataCompressor.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkSmartPointer.h>
#include <vtkZLibDataCompressor.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/vtk_messages.h"
#include "nodes/io/vtk_xml_block.h"
#include "nodes/io/vtk_xml_layout.h"

namespace mf::nodes::io {

namespace {

using u64 = std::uint64_t;
const char* const kCorrupt = "the file is truncated or corrupt; export it again";
// deflate's largest expansion: a 258-byte match coded in 2 bits.
constexpr u64 kZlibMaxRatio = 1032;

struct Format {
  int header_bytes = 4;
  bool big_endian = false;
  std::string compressor;  // empty: none
};

u64 word_value(const unsigned char* p, int bytes, bool big_endian) {
  u64 v = 0;
  for (int i = 0; i < bytes; ++i) v |= u64{p[big_endian ? bytes - 1 - i : i]} << (8 * i);
  return v;
}

// Bytes per value of a VTK XML type name; 0 for String and types VTK does not know (left to VTK).
int word_size(const std::string& type) {
  static const std::map<std::string, int> sizes = {{"Int8", 1},  {"UInt8", 1},   {"Int16", 2},   {"UInt16", 2},
                                                   {"Int32", 4}, {"UInt32", 4},  {"Int64", 8},   {"UInt64", 8},
                                                   {"Float32", 4}, {"Float64", 8}, {"Char", 1},  {"UChar", 1}};
  auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

// A <Piece>'s section of cells: an "offsets" array of one value per cell (the end of each cell in
// "connectivity"), and other arrays with one value per cell.
struct CellSection {
  std::string element;             // Cells, Verts, Lines, Strips, Polys
  std::string count;               // the <Piece> attribute that counts its cells
  std::vector<std::string> sized;  // the names of the arrays with one value per cell
  bool triangles = false;          // read_vtp makes at most one triangle (3 int64) per connectivity value
};

const std::vector<CellSection>& cell_sections(VtkXmlKind kind) {
  static const std::vector<CellSection> grid = {{"Cells", "NumberOfCells", {"offsets", "types"}}};
  static const std::vector<CellSection> poly = {{"Verts", "NumberOfVerts", {"offsets"}},
                                                {"Lines", "NumberOfLines", {"offsets"}},
                                                {"Strips", "NumberOfStrips", {"offsets"}, true},
                                                {"Polys", "NumberOfPolys", {"offsets"}, true}};
  return kind == VtkXmlKind::unstructured_grid ? grid : poly;
}

struct PieceCounts {
  u64 points = 0;
  std::vector<u64> sections;  // cells per cell section
  u64 cells = 0;              // all of them (saturated at 2^64 - 1)
};

u64 saturated_sum(u64 a, u64 b) { return __builtin_add_overflow(a, b, &a) ? ~u64{0} : a; }

class Checker {
 public:
  Checker(const std::filesystem::path& path, std::ifstream& in, VtkXmlKind kind)
      : path_(path), in_(in), sections_(cell_sections(kind)) {}
  void run();

 private:
  const std::filesystem::path& path_;
  std::ifstream& in_;
  const std::vector<CellSection>& sections_;
  VtkXmlLayout layout_;
  Format format_;
  u64 appended_begin_ = 0, appended_end_ = 0;
  bool appended_base64_ = false;
  std::vector<PieceCounts> pieces_;

  std::string at(int line) const { return path_.string() + ":" + std::to_string(line); }
  [[noreturn]] void fail(const VtkXmlArray& a, const std::string& what) const {
    throw Error(at(a.line) + ": " + label(a) + " " + what, kCorrupt);
  }
  static std::string label(const VtkXmlArray& a) {
    const std::string* name = a.attribute("Name");
    return (name ? "array '" + *name + "'" : std::string("an unnamed array")) + " (in <" + a.section + ">)";
  }
  u64 count_attribute(const VtkXmlElement& e, const char* key, bool required) const;
  void read_format();
  void find_appended_data();
  u64 component_count(const VtkXmlArray& a) const;
  const CellSection* section_of(const VtkXmlArray& a) const;
  std::string cells_why(const PieceCounts& counts) const;
  std::optional<u64> expected_values(const VtkXmlArray& a, std::string& why) const;
  BlockReader open_block(const VtkXmlArray& a);
  void check_binary(const VtkXmlArray& a, std::optional<u64> expected_bytes, const std::string& why,
                    std::vector<unsigned char>* decoded);
  void check_ascii(const VtkXmlArray& a, std::optional<u64> expected, const std::string& why, std::optional<double>* last);
  std::optional<u64> last_offset(const VtkXmlArray& a, u64 cells, const std::string& count);
  void check_piece_memory();
  std::map<std::pair<int, std::string>, u64> connectivity_sizes();
  void check_array(const VtkXmlArray& a, const std::map<std::pair<int, std::string>, u64>& connectivity);
};

u64 Checker::count_attribute(const VtkXmlElement& e, const char* key, bool required) const {
  const std::string* s = e.attribute(key);
  if (!s) {
    if (required) throw Error(at(e.line) + ": <Piece> has no " + key + " attribute", kCorrupt);
    return 0;
  }
  u64 v = 0;
  auto [end, ec] = std::from_chars(s->data(), s->data() + s->size(), v);
  if (ec != std::errc() || end != s->data() + s->size() || v > INT64_MAX)
    throw Error(at(e.line) + ": " + key + "=\"" + *s + "\" is not a count (a whole number >= 0)", kCorrupt);
  return v;
}

void Checker::read_format() {
  if (const auto* h = layout_.file.attribute("header_type")) {
    if (*h == "UInt64") format_.header_bytes = 8;
    else if (*h != "UInt32")
      throw Error(at(layout_.file.line) + ": header_type=\"" + *h + "\" is neither UInt32 nor UInt64", kCorrupt);
  }
  if (const auto* b = layout_.file.attribute("byte_order")) {
    if (*b == "BigEndian") format_.big_endian = true;
    else if (*b != "LittleEndian")
      throw Error(at(layout_.file.line) + ": byte_order=\"" + *b + "\" is neither LittleEndian nor BigEndian", kCorrupt);
  }
  if (const auto* c = layout_.file.attribute("compressor"); c && !c->empty()) {
    if (*c != "vtkZLibDataCompressor" && *c != "vtkLZ4DataCompressor" && *c != "vtkLZMADataCompressor")
      throw Error(at(layout_.file.line) + ": unknown compressor=\"" + *c + "\"",
                  "VTK 9.1 reads vtkZLibDataCompressor, vtkLZ4DataCompressor and vtkLZMADataCompressor");
    format_.compressor = *c;
  }
}

// As VTK finds it: after the tag's '>' and any blanks, past one '_'; it ends where </AppendedData> starts
// (or at the end of a file cut short).
void Checker::find_appended_data() {
  if (!layout_.appended) return;
  const std::string* encoding = layout_.appended->attribute("encoding");
  appended_base64_ = !(encoding && *encoding == "raw");
  const u64 size = std::filesystem::file_size(path_);
  in_.seekg(static_cast<std::streamoff>(layout_.appended_tag));
  char c = 0;
  u64 pos = layout_.appended_tag;
  while (in_.get(c) && (++pos, c != '>')) {}
  while (in_.get(c) && (++pos, c == ' ' || c == '\t' || c == '\n' || c == '\r')) {}
  appended_begin_ = c == '_' ? pos : pos - 1;
  in_.clear();
  appended_end_ = size;
  const u64 tail = std::min<u64>(size - std::min(size, appended_begin_), 4096);
  std::string end(tail, '\0');
  in_.seekg(static_cast<std::streamoff>(size - tail));
  in_.read(end.data(), static_cast<std::streamsize>(tail));
  in_.clear();
  if (auto at = end.rfind("</AppendedData>"); at != std::string::npos) appended_end_ = size - tail + at;
  appended_end_ = std::max(appended_end_, appended_begin_);
}

// VTK holds it in an int, and loops for ever on some values that do not fit.
u64 Checker::component_count(const VtkXmlArray& a) const {
  const std::string* comps = a.attribute("NumberOfComponents");
  if (!comps) return 1;
  u64 components = 0;
  auto [end, ec] = std::from_chars(comps->data(), comps->data() + comps->size(), components);
  if (ec != std::errc() || end != comps->data() + comps->size() || components == 0 || components > INT32_MAX)
    fail(a, "has NumberOfComponents=\"" + *comps + "\", which is not a count from 1 to 2147483647");
  return components;
}

// The cell section an array of a piece belongs to, or nullptr.
const CellSection* Checker::section_of(const VtkXmlArray& a) const {
  if (a.piece < 0) return nullptr;
  for (const auto& s : sections_)
    if (s.element == a.section) return &s;
  return nullptr;
}

// What counts a piece's cells: NumberOfCells, or for poly data the sum of its four sections.
std::string Checker::cells_why(const PieceCounts& counts) const {
  if (sections_.size() == 1) return sections_[0].count + "=\"" + std::to_string(counts.cells) + "\"";
  std::string sum;
  for (const auto& s : sections_) sum += (sum.empty() ? "" : " + ") + s.count;
  return "the piece's " + std::to_string(counts.cells) + " cells (" + sum + ")";
}

// How many values the array must hold, from its piece's counts (nullopt: the file does not say, or it
// overflows; `why` then stays empty or says so).
std::optional<u64> Checker::expected_values(const VtkXmlArray& a, std::string& why) const {
  const u64 components = component_count(a);
  const std::string* name = a.attribute("Name");
  const std::string type = a.attribute("type") ? *a.attribute("type") : std::string();
  const std::string per = std::to_string(components) + " component" + (components == 1 ? "" : "s") + " of " + type;
  if (a.piece < 0) {
    if (!a.attribute("NumberOfTuples")) return std::nullopt;
    const u64 tuples = count_attribute(a, "NumberOfTuples", true);
    why = "NumberOfTuples=\"" + std::to_string(tuples) + "\" x " + per;
    return checked_product({tuples, components});
  }
  const PieceCounts& counts = pieces_[static_cast<std::size_t>(a.piece)];
  if (a.section == "Points" || a.section == "PointData") {
    why = "NumberOfPoints=\"" + std::to_string(counts.points) + "\" x " + per;
    return checked_product({counts.points, components});
  }
  if (a.section == "CellData") {
    why = cells_why(counts) + " x " + per;
    return checked_product({counts.cells, components});
  }
  if (const CellSection* s = section_of(a); s && name && std::find(s->sized.begin(), s->sized.end(), *name) != s->sized.end()) {
    const u64 cells = counts.sections[static_cast<std::size_t>(s - sections_.data())];
    why = s->count + "=\"" + std::to_string(cells) + "\" x " + per;
    return checked_product({cells, components});
  }
  return std::nullopt;  // connectivity (sized by the offsets), faces, face offsets
}

BlockReader Checker::open_block(const VtkXmlArray& a) {
  const std::string* fmt = a.attribute("format");
  if (fmt && *fmt == "appended") {
    if (!layout_.appended) fail(a, "is format=\"appended\" but the file has no <AppendedData>");
    const std::string* offset_text = a.attribute("offset");
    u64 offset = 0;
    if (!offset_text || std::from_chars(offset_text->data(), offset_text->data() + offset_text->size(), offset).ec != std::errc())
      fail(a, "has no offset=\"...\" (a count) into the appended data");
    const u64 length = appended_end_ - appended_begin_;
    if (offset >= length)
      fail(a, "starts at offset " + std::to_string(offset) + " of the appended data, which holds only " +
                  std::to_string(length) + (appended_base64_ ? " characters" : " bytes"));
    return BlockReader(in_, appended_begin_ + offset, appended_end_, appended_base64_);
  }
  return BlockReader(in_, a.text_begin, a.has_text ? a.text_end : a.text_begin, true);
}

// Checks a binary array's header against the bytes that follow it in the file and against what the array
// must hold (`expected_bytes`); `decoded` (if given) receives those expected bytes, uncompressed.
void Checker::check_binary(const VtkXmlArray& a, std::optional<u64> expected_bytes, const std::string& why,
                           std::vector<unsigned char>* decoded) {
  BlockReader block = open_block(a);
  const int hb = format_.header_bytes;
  unsigned char word[8];
  auto read_word = [&](u64& out) {
    if (!block.read(word, static_cast<std::size_t>(hb))) return false;
    out = word_value(word, hb, format_.big_endian);
    return true;
  };
  auto need = [&](u64 total) {
    if (expected_bytes && total < *expected_bytes)
      fail(a, "holds " + std::to_string(total) + " bytes, but " + why + " need " + std::to_string(*expected_bytes));
  };
  const std::size_t wanted = decoded && expected_bytes ? static_cast<std::size_t>(*expected_bytes) : 0;
  if (format_.compressor.empty()) {
    u64 size = 0;
    if (!read_word(size)) fail(a, "ends before its data header");
    if (size > block.left())
      fail(a, "has a data header that says " + std::to_string(size) + " bytes, but only " + std::to_string(block.left()) +
                  " follow in the file");
    need(size);
    if (decoded) {
      decoded->resize(wanted);
      if (!block.read(decoded->data(), wanted)) fail(a, "ends before its data");
    }
    return;
  }
  u64 blocks = 0, block_size = 0, last_size = 0;
  if (!read_word(blocks) || !read_word(block_size) || !read_word(last_size)) fail(a, "ends before its compression header");
  const auto header = checked_product({blocks, static_cast<u64>(hb)});
  if (!header || *header > block.left())
    fail(a, "has a compression header that lists " + std::to_string(blocks) + " blocks, more than the " +
                std::to_string(block.left()) + " bytes that follow in the file can hold");
  if (blocks > 0 && (block_size == 0 || last_size > block_size))
    fail(a, "has a compression header with blocks of " + std::to_string(block_size) + " bytes and a last block of " +
                std::to_string(last_size));
  std::vector<u64> compressed(static_cast<std::size_t>(blocks));
  u64 total_compressed = 0;
  for (auto& c : compressed)
    if (!read_word(c) || __builtin_add_overflow(total_compressed, c, &total_compressed))
      fail(a, "has a corrupt compression header");
  block.restart();
  if (total_compressed > block.left())
    fail(a, "has compressed blocks of " + std::to_string(total_compressed) + " bytes in all, but only " +
                std::to_string(block.left()) + " follow in the file");
  u64 size = 0;
  if (blocks > 0) {
    const auto full = checked_product({blocks - 1, block_size});
    if (!full || __builtin_add_overflow(*full, last_size ? last_size : block_size, &size))
      fail(a, "has a compression header whose sizes overflow");
  }
  need(size);
  auto raw_size = [&](std::size_t b) { return b + 1 == compressed.size() && last_size ? last_size : block_size; };
  for (std::size_t b = 0; b < compressed.size(); ++b)
    if (format_.compressor == "vtkZLibDataCompressor" && raw_size(b) / kZlibMaxRatio > compressed[b])
      fail(a, "has compressed block " + std::to_string(b + 1) + " of " + std::to_string(compressed[b]) + " bytes that claims " +
                  std::to_string(raw_size(b)) + " bytes, more than zlib can expand it to");
  // VTK decompresses into a buffer of one block.
  const u64 largest = blocks > 1 || last_size == 0 ? block_size : last_size;
  require_memory(largest, "'" + path_.string() + "' (" + label(a) + ": compressed blocks of " + std::to_string(largest) +
                              " bytes)");
  if (!decoded) return;
  vtkSmartPointer<vtkDataCompressor> compressor;
  if (format_.compressor == "vtkZLibDataCompressor") compressor = vtkSmartPointer<vtkZLibDataCompressor>::New();
  else if (format_.compressor == "vtkLZ4DataCompressor") compressor = vtkSmartPointer<vtkLZ4DataCompressor>::New();
  else compressor = vtkSmartPointer<vtkLZMADataCompressor>::New();
  VtkMessages messages;
  messages.watch(compressor);
  decoded->clear();
  std::vector<unsigned char> packed, unpacked;
  for (std::size_t b = 0; b < compressed.size() && decoded->size() < wanted; ++b) {
    packed.resize(static_cast<std::size_t>(compressed[b]));
    unpacked.resize(static_cast<std::size_t>(raw_size(b)));
    if (!block.read(packed.data(), packed.size()) ||
        compressor->Uncompress(packed.data(), packed.size(), unpacked.data(), unpacked.size()) != unpacked.size())
      fail(a, "has compressed block " + std::to_string(b + 1) + " that does not decompress");
    decoded->insert(decoded->end(), unpacked.begin(),
                    unpacked.begin() + static_cast<std::ptrdiff_t>(std::min(unpacked.size(), wanted - decoded->size())));
  }
}

// Counts an ASCII array's numbers (and keeps the last of the first `expected` when asked).
void Checker::check_ascii(const VtkXmlArray& a, std::optional<u64> expected, const std::string& why,
                         std::optional<double>* last) {
  u64 count = 0;
  std::string token;
  auto finish_token = [&] {
    if (token.empty()) return;
    ++count;
    if (last && expected && count == *expected) {
      double v = 0;
      auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
      if (ec != std::errc() || end != token.data() + token.size()) fail(a, "holds '" + token.substr(0, 40) + "', not a number");
      *last = v;
    }
    token.clear();
  };
  in_.seekg(static_cast<std::streamoff>(a.text_begin));
  std::vector<char> chunk(1 << 16);
  u64 left = a.has_text ? a.text_end - a.text_begin : 0;
  while (left > 0 && (!expected || count < *expected)) {
    in_.read(chunk.data(), static_cast<std::streamsize>(std::min<u64>(left, chunk.size())));
    const auto n = static_cast<std::size_t>(in_.gcount());
    if (n == 0) break;
    left -= n;
    for (std::size_t i = 0; i < n; ++i) {
      const char c = chunk[i];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') finish_token();
      else if (token.size() < 64) token += c;
    }
  }
  finish_token();
  in_.clear();
  if (expected && count < *expected)
    fail(a, "holds " + std::to_string(count) + " numbers, but " + why + " need " + std::to_string(*expected));
}

// The last cell offset of a piece, which VTK takes as the connectivity's length (nullopt: not decodable here).
std::optional<u64> Checker::last_offset(const VtkXmlArray& a, u64 cells, const std::string& count) {
  const std::string type = a.attribute("type") ? *a.attribute("type") : std::string();
  const int ws = word_size(type);
  if (cells == 0 || ws == 0) return std::nullopt;
  const std::string why = count + "=\"" + std::to_string(cells) + "\" x 1 component of " + type;
  const std::string* fmt = a.attribute("format");
  double value = 0;
  if (fmt && *fmt == "ascii") {
    std::optional<double> last;
    check_ascii(a, cells, why, &last);
    value = *last;
  } else {
    std::vector<unsigned char> data;
    const auto bytes = checked_product({cells, static_cast<u64>(ws)});
    check_binary(a, bytes, why, &data);
    const unsigned char* p = data.data() + (cells - 1) * static_cast<u64>(ws);
    const u64 raw = word_value(p, ws, format_.big_endian);
    const bool is_signed = type[0] == 'I' || type == "Char";
    if (type == "Float32") value = std::bit_cast<float>(static_cast<std::uint32_t>(raw));
    else if (type == "Float64") value = std::bit_cast<double>(raw);
    else if (is_signed) value = static_cast<double>(static_cast<std::int64_t>(raw << (64 - 8 * ws)) >> (64 - 8 * ws));
    else value = static_cast<double>(raw);
  }
  if (!(value >= 0) || value > 9.0e18) fail(a, "ends with the offset " + std::to_string(value) + ", which is not a count");
  return static_cast<u64>(value);
}

// The pieces' counts, and the memory they ask of VTK and morphflow together.
void Checker::check_piece_memory() {
  u64 points = 0, cells = 0;
  std::vector<u64> section_totals(sections_.size());
  for (const auto& p : layout_.pieces) {
    PieceCounts counts;
    counts.points = count_attribute(p, "NumberOfPoints", true);
    for (std::size_t s = 0; s < sections_.size(); ++s) {
      counts.sections.push_back(count_attribute(p, sections_[s].count.c_str(), false));
      counts.cells = saturated_sum(counts.cells, counts.sections.back());
      section_totals[s] = saturated_sum(section_totals[s], counts.sections.back());
    }
    points = saturated_sum(points, counts.points);
    cells = saturated_sum(cells, counts.cells);
    pieces_.push_back(std::move(counts));
  }
  // VTK's copy and morphflow's: per point 3 doubles, per cell an offset, a type byte and at least one node id.
  const auto point_bytes = checked_product({points, 2 * 24}), cell_bytes = checked_product({cells, 2 * 17});
  std::optional<u64> total;
  if (point_bytes && cell_bytes && *point_bytes <= ~u64{0} - *cell_bytes) total = *point_bytes + *cell_bytes;
  std::string counts = "NumberOfPoints=\"" + std::to_string(points) + "\"";
  for (std::size_t s = 0; s < sections_.size(); ++s)
    counts += ", " + sections_[s].count + "=\"" + std::to_string(section_totals[s]) + "\"";
  require_memory(total, "'" + path_.string() + "' (" + counts + ")");
}

// (piece, cell section) -> the length of its connectivity, from the last value of its offsets (VTK reads
// the first array of each name).
std::map<std::pair<int, std::string>, u64> Checker::connectivity_sizes() {
  std::map<std::pair<int, std::string>, u64> sizes;
  std::set<std::pair<int, std::string>> seen;
  for (const auto& a : layout_.arrays) {
    const std::string* name = a.attribute("Name");
    const CellSection* s = section_of(a);
    if (!s || !name || *name != "offsets" || !seen.insert({a.piece, s->element}).second) continue;
    if (*a.attribute("format") != "appended" && !a.has_text) continue;
    const u64 cells = pieces_[static_cast<std::size_t>(a.piece)].sections[static_cast<std::size_t>(s - sections_.data())];
    if (auto n = last_offset(a, cells, s->count)) sizes[{a.piece, s->element}] = *n;
  }
  return sizes;
}

void Checker::check_array(const VtkXmlArray& a, const std::map<std::pair<int, std::string>, u64>& connectivity) {
  const std::string type = a.attribute("type") ? *a.attribute("type") : std::string();
  const int ws = word_size(type);
  if (ws == 0) return;  // strings and unknown types: VTK sizes them itself
  const std::string& format = *a.attribute("format");
  if (format != "appended" && !a.has_text) return;  // no data: nothing for VTK to allocate from
  std::string why;
  std::optional<u64> values = expected_values(a, why);
  const std::string* name = a.attribute("Name");
  const CellSection* s = section_of(a);
  u64 memory_per_value = static_cast<u64>(ws);
  if (s && name && *name == "connectivity") {
    const auto it = connectivity.find({a.piece, s->element});
    if (it != connectivity.end()) {
      values = it->second;
      why = "the last cell offset (" + std::to_string(*values) + ") x 1 component of " + type;
      // VTK's 64-bit copy, and a triangle of 3 int64 for each value (at most) in read_vtp.
      if (s->triangles) memory_per_value = std::max<u64>(memory_per_value, 8) + 24;
    }
  }
  if (why.empty()) {  // the file does not say how long: check that the header fits the file
    if (format != "ascii") check_binary(a, std::nullopt, why, nullptr);
    return;
  }
  const auto bytes = values ? checked_product({*values, static_cast<u64>(ws)}) : std::nullopt;
  require_memory(values ? checked_product({*values, memory_per_value}) : std::nullopt,
                 "'" + path_.string() + "' (" + label(a) + ": " + why + ")");
  if (format == "ascii") check_ascii(a, values, why, nullptr);
  else check_binary(a, bytes, why, nullptr);
}

void Checker::run() {
  layout_ = read_vtk_xml_layout(path_, in_);
  read_format();
  find_appended_data();
  check_piece_memory();
  for (const auto& a : layout_.arrays) {
    const std::string format = a.attribute("format") ? *a.attribute("format") : std::string();
    if (format != "ascii" && format != "binary" && format != "appended")
      fail(a, "has format=\"" + format + "\"; VTK reads ascii, binary and appended");
    component_count(a);
  }
  const auto connectivity = connectivity_sizes();
  for (const auto& a : layout_.arrays) check_array(a, connectivity);
}

}  // namespace

void check_vtk_xml(const std::filesystem::path& path, VtkXmlKind kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'", "check the file's permissions");
  Checker(path, in, kind).run();
}

}  // namespace mf::nodes::io
