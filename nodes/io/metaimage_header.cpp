#include "nodes/io/metaimage_header.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace fs = std::filesystem;

namespace {

// ITK writes headers of a few hundred bytes; a file without ElementDataFile this early is not a header.
constexpr std::size_t kMaxHeaderBytes = 1 << 20;

// The keys morphflow reads (MetaIO's names; Position and Origin alias Offset, Rotation and Orientation
// alias TransformMatrix, ElementByteOrderMSB aliases BinaryDataByteOrderMSB). Others are skipped, as
// MetaIO skips them.
const char* const kKeys[] = {
    "ObjectType", "FileFormatVersion", "NDims", "DimSize", "ElementType", "ElementNumberOfChannels",
    "ElementSpacing", "ElementSize", "Offset", "Position", "Origin", "TransformMatrix", "Rotation", "Orientation",
    "BinaryData", "BinaryDataByteOrderMSB", "ElementByteOrderMSB", "CompressedData", "CompressedDataSize",
    "HeaderSize", "ElementDataFile"};

struct ElementName {
  const char* name;
  MetaElement element;
  int bytes;
};
constexpr ElementName kElements[] = {
    {"MET_CHAR", MetaElement::Int8, 1},       {"MET_UCHAR", MetaElement::UInt8, 1},
    {"MET_SHORT", MetaElement::Int16, 2},     {"MET_USHORT", MetaElement::UInt16, 2},
    {"MET_INT", MetaElement::Int32, 4},       {"MET_UINT", MetaElement::UInt32, 4},
    {"MET_LONG", MetaElement::Int32, 4},      {"MET_ULONG", MetaElement::UInt32, 4},
    {"MET_LONG_LONG", MetaElement::Int64, 8}, {"MET_ULONG_LONG", MetaElement::UInt64, 8},
    {"MET_FLOAT", MetaElement::Float32, 4},   {"MET_DOUBLE", MetaElement::Float64, 8},
};

struct Field {
  std::string value;
  int line = 0;
};
using Fields = std::map<std::string, Field>;

bool is_key(const std::string& key) {
  for (const char* k : kKeys)
    if (key == k) return true;
  return false;
}

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return std::string(s.substr(first, s.find_last_not_of(" \t") - first + 1));
}

// A header line as a message shows it: at most 40 characters, control bytes escaped.
std::string shown(std::string_view s) {
  std::string out;
  for (unsigned char c : s.substr(0, 40)) {
    if (c >= 0x20 && c != 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return "'" + out + (s.size() > 40 ? "...'" : "'");
}

bool is_text(std::string_view s) {
  for (unsigned char c : s)
    if ((c < 0x20 && c != '\t') || c == 0x7f) return false;
  return true;
}

Error line_error(const std::string& name, int line, const std::string& what, const std::string& help) {
  return Error("'" + name + "':" + std::to_string(line) + ": " + what, help);
}

// The known `Key = Value` lines up to ElementDataFile; `header_end` becomes the byte after that line.
Fields read_fields(const fs::path& path, std::uint64_t& header_end) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + name + "': " + std::strerror(errno), "check that the file is readable");
  std::string text(kMaxHeaderBytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  Fields fields;
  std::size_t pos = 0;
  for (int number = 1; pos < text.size(); ++number) {
    const auto eol = text.find('\n', pos);
    if (eol == std::string::npos && text.size() == kMaxHeaderBytes)
      throw Error("'" + name + "' has no ElementDataFile line in its first MiB, so it is not a MetaImage header",
                  "check that the file is a .mha or .mhd written by ITK, 3D Slicer or morphflow");
    std::string_view raw(text.data() + pos, (eol == std::string::npos ? text.size() : eol) - pos);
    pos = eol == std::string::npos ? text.size() : eol + 1;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    const std::string line = trim(raw);
    if (line.empty()) continue;
    const auto sep = line.find_first_of("=:");  // MetaIO accepts both
    if (sep == std::string::npos || sep == 0 || !is_text(line))
      throw line_error(name, number, "not a 'Key = Value' header line: " + shown(line),
                       "a MetaImage header is text lines such as 'NDims = 3', up to the ElementDataFile line; fix or "
                       "remove this line");
    const std::string key = trim(line.substr(0, sep));
    if (is_key(key)) {
      if (auto it = fields.find(key); it != fields.end())
        throw line_error(name, number, key + " is given twice (also on line " + std::to_string(it->second.line) + ")",
                         "keep one " + key + " line");
      fields[key] = {trim(line.substr(sep + 1)), number};
    }
    if (key == "ElementDataFile") {
      header_end = pos;
      return fields;
    }
  }
  throw Error("'" + name + "' has no ElementDataFile line",
              "a MetaImage header needs NDims, DimSize, ElementType and, last, ElementDataFile");
}

const Field* find(const Fields& fields, const char* key) {
  auto it = fields.find(key);
  return it == fields.end() ? nullptr : &it->second;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while ((pos = s.find_first_not_of(" \t", pos)) != std::string::npos) {
    const auto end = std::min(s.find_first_of(" \t", pos), s.size());
    out.push_back(s.substr(pos, end - pos));
    pos = end;
  }
  return out;
}

// A whole number, or nullopt when it does not fit in 64 bits; throws for anything else.
std::optional<std::int64_t> parse_int(const std::string& name, const Field& f, const char* key, const std::string& text) {
  std::int64_t v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (end == text.data() + text.size() && ec == std::errc::result_out_of_range) return std::nullopt;
  if (text.empty() || ec != std::errc() || end != text.data() + text.size())
    throw line_error(name, f.line, std::string(key) + " = " + shown(f.value) + " is not a whole number",
                     std::string("fix the ") + key + " line");
  return v;
}

std::int64_t parse_int_in(const std::string& name, const Field& f, const char* key, std::int64_t lo, std::int64_t hi,
                          const std::string& help) {
  const auto v = parse_int(name, f, key, f.value);
  if (!v || *v < lo || *v > hi)
    throw line_error(name, f.line, std::string(key) + " = " + f.value + " is out of range (" + std::to_string(lo) +
                                       " to " + std::to_string(hi) + ")",
                     help);
  return *v;
}

void require_count(const std::string& name, const Field& f, const char* key, std::size_t got, std::size_t want, int ndims) {
  if (got != want)
    throw line_error(name, f.line,
                     std::string(key) + " has " + std::to_string(got) + " values, but NDims = " + std::to_string(ndims) +
                         " needs " + std::to_string(want),
                     std::string("fix the ") + key + " line");
}

std::vector<double> parse_numbers(const std::string& name, const Field& f, const char* key, std::size_t want, int ndims) {
  const auto list = words(f.value);
  require_count(name, f, key, list.size(), want, ndims);
  std::vector<double> out;
  for (const auto& w : list) {
    double v = 0;
    auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(v))
      throw line_error(name, f.line, std::string(key) + " value '" + w + "' is not a finite number",
                       std::string("fix the ") + key + " line");
    out.push_back(v);
  }
  return out;
}

bool parse_bool(const std::string& name, const Field& f, const char* key) {
  static const char* const kTrue[] = {"True", "true", "TRUE", "1"}, * const kFalse[] = {"False", "false", "FALSE", "0"};
  for (const char* t : kTrue)
    if (f.value == t) return true;
  for (const char* t : kFalse)
    if (f.value == t) return false;
  throw line_error(name, f.line, std::string(key) + " = " + shown(f.value) + " is not True or False",
                   std::string("write ") + key + " = True or " + key + " = False");
}

// The last of `keys` given wins, as in MetaIO.
const Field* last_of(const Fields& fields, std::initializer_list<const char*> keys, const char*& key) {
  const Field* found = nullptr;
  for (const char* k : keys)
    if (const Field* f = find(fields, k)) found = f, key = k;
  return found;
}

int check_ndims(const Fields& fields, const std::string& name) {
  const Field* f = find(fields, "NDims");
  if (!f) throw Error("'" + name + "' has no NDims line", "a MetaImage header needs NDims, DimSize, ElementType and ElementDataFile");
  const auto v = parse_int(name, *f, "NDims", f->value);
  if (!v || *v < 2 || *v > 4)
    throw Error("'" + name + "' has an unsupported dimension (NDims = " + f->value + ")", "morphflow reads 2D and 3D MetaImages");
  return static_cast<int>(*v);
}

void read_sizes(const Fields& fields, const std::string& name, MetaImageHeader& h) {
  const Field* f = find(fields, "DimSize");
  if (!f) throw Error("'" + name + "' has no DimSize line", "give the image size, e.g. DimSize = 256 256 128");
  const auto list = words(f->value);
  require_count(name, *f, "DimSize", list.size(), static_cast<std::size_t>(h.ndims), h.ndims);
  for (int i = 0; i < h.ndims; ++i) {
    const auto v = parse_int(name, *f, "DimSize", list[i]);
    if (!v) throw line_error(name, f->line, "DimSize " + std::to_string(i) + " = " + list[i] + " is out of range", "fix the DimSize line");
    if (*v < 1)
      throw Error("'" + name + "' has a corrupt header (DimSize " + std::to_string(i) + " = " + std::to_string(*v) + ")",
                  "fix the DimSize line of the header");
    if (i < 3) h.dims[i] = *v;
    else if (*v > 1)
      throw Error("'" + name + "' is 4D (" + std::to_string(*v) + " time points) but a 3D volume is required",
                  "extract one volume first");
  }
  const Field* type = find(fields, "ElementType");
  if (!type) throw Error("'" + name + "' has no ElementType line", "give the voxel type, e.g. ElementType = MET_FLOAT");
  const ElementName* e = nullptr;
  for (const auto& k : kElements)
    if (type->value == k.name) e = &k;
  if (!e)
    throw Error("'" + name + "' has an unsupported ElementType " + shown(type->value),
                "use an integer or floating-point type: MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, "
                "MET_LONG, MET_ULONG, MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT or MET_DOUBLE");
  h.element = e->element;
  h.element_bytes = e->bytes;
  if (const Field* c = find(fields, "ElementNumberOfChannels")) {
    const auto v = parse_int(name, *c, "ElementNumberOfChannels", c->value);
    if (!v || *v < 1 || *v > kMaxComponents)
      throw Error("'" + name + "' has ElementNumberOfChannels = " + c->value + "; morphflow reads 1 to " +
                      std::to_string(kMaxComponents) + " channels",
                  "the header is corrupt, or extract the channels you need first");
    h.channels = *v;
  }
}

void read_geometry(const Fields& fields, const std::string& name, MetaImageHeader& h) {
  const int n = h.ndims, nd = std::min(n, 3);
  const char* key = nullptr;
  if (const Field* f = last_of(fields, {"ElementSize", "ElementSpacing"}, key)) {
    const auto v = parse_numbers(name, *f, key, n, n);
    for (int c = 0; c < nd; ++c) h.spacing[c] = v[c];
  }
  if (const Field* f = last_of(fields, {"Offset", "Position", "Origin"}, key)) {
    const auto v = parse_numbers(name, *f, key, n, n);
    for (int r = 0; r < nd; ++r) h.offset[r] = v[r];
  }
  if (const Field* f = last_of(fields, {"Orientation", "Rotation", "TransformMatrix"}, key)) {
    const auto v = parse_numbers(name, *f, key, static_cast<std::size_t>(n * n), n);
    for (int c = 0; c < nd; ++c)
      for (int r = 0; r < nd; ++r) h.direction[3 * c + r] = v[c * n + r];  // axis c's direction at [c * n + r]
  }
}

void read_storage(const Fields& fields, const std::string& name, MetaImageHeader& h) {
  if (const Field* f = find(fields, "BinaryData")) h.binary = parse_bool(name, *f, "BinaryData");
  const char* key = nullptr;
  if (const Field* f = last_of(fields, {"ElementByteOrderMSB", "BinaryDataByteOrderMSB"}, key)) h.msb = parse_bool(name, *f, key);
  if (const Field* f = find(fields, "CompressedData")) h.compressed = parse_bool(name, *f, "CompressedData");
  if (const Field* f = find(fields, "CompressedDataSize"))
    h.compressed_size = static_cast<std::uint64_t>(
        parse_int_in(name, *f, "CompressedDataSize", 0, INT64_MAX, "give the size of the compressed data in bytes"));
  if (const Field* f = find(fields, "HeaderSize"))
    h.header_size = parse_int_in(name, *f, "HeaderSize", -1, INT64_MAX, "give the bytes to skip, or -1 for data at the end");
  h.data_file = find(fields, "ElementDataFile")->value;
  if (h.compressed && !h.binary)
    throw Error("'" + name + "' says CompressedData = True for text (BinaryData = False) values",
                "fix the header: compressed data is binary");
}

}  // namespace

std::uint64_t MetaImageHeader::value_count() const {
  return static_cast<std::uint64_t>(dims[0]) * static_cast<std::uint64_t>(dims[1]) *
         static_cast<std::uint64_t>(dims[2]) * static_cast<std::uint64_t>(channels);
}

std::uint64_t MetaImageHeader::data_bytes() const { return value_count() * static_cast<std::uint64_t>(element_bytes); }

MetaImageHeader read_metaimage_header(const fs::path& path) {
  require_file(path);
  const std::string name = path.string();
  MetaImageHeader h;
  const Fields fields = read_fields(path, h.header_end);
  if (const Field* f = find(fields, "ObjectType"); f && f->value != "Image")
    throw Error("'" + name + "' holds a MetaIO object of type " + shown(f->value) + ", not an image",
                "give a MetaImage (ObjectType = Image)");
  if (const Field* f = find(fields, "FileFormatVersion"); f && f->value != "0")
    throw Error("'" + name + "' has FileFormatVersion = " + f->value + ", which morphflow does not read",
                "save the image again with ITK or 3D Slicer, which write version 0 headers");
  h.ndims = check_ndims(fields, name);
  read_sizes(fields, name, h);
  require_volume_memory(path, h.dims, h.channels, h.element_bytes);
  read_geometry(fields, name, h);
  read_storage(fields, name, h);
  return h;
}

MetaImageData locate_metaimage_data(const MetaImageHeader& h, const fs::path& header_path, bool allow_outside_data) {
  const std::string name = header_path.string();
  const std::string& named = h.data_file;
  if (named.empty())
    throw Error("'" + name + "' has an empty ElementDataFile", "name the data file, or write LOCAL for data after the header");
  if (named.rfind("LIST", 0) == 0 || named.find('%') != std::string::npos)
    throw Error("'" + name + "' keeps its voxel data in several files (ElementDataFile = " + named +
                    "), which morphflow does not read",
                "join them into one file first, e.g. in SimpleITK: WriteImage(ReadImage('" + name + "'), 'joined.mha')");
  MetaImageData d;
  std::uint64_t start = 0;
  if (named == "LOCAL" || named == "Local" || named == "local") {
    d.file = header_path;
    start = h.header_end;
  } else {
    const fs::path file(named);
    if (!allow_outside_data) {
      std::string rule;
      if (file.has_root_path()) rule = "it is an absolute path";
      else if (auto norm = file.lexically_normal(); !norm.empty() && *norm.begin() == "..")
        rule = "'..' climbs out of the header's folder";
      if (!rule.empty())
        throw Error("'" + name + "' names a data file outside its folder: ElementDataFile = " + named + " (" + rule + ")",
                    "keep the data file in the header's folder or below it, or let this input read outside it with "
                    "the input option allow_outside_data: true");
    }
    d.file = file.has_root_path() ? file : header_path.parent_path() / file;
    const std::string data = std::string("'") + d.file.string() + "', the data file named by '" + name + "'";
    std::error_code ec;
    const auto status = fs::status(d.file, ec);
    if (status.type() == fs::file_type::not_found)
      throw Error("cannot open " + data + ": no such file",
                  "keep the .raw file beside its .mhd header, or fix its ElementDataFile line");
    if (ec) throw Error("cannot open " + data + ": " + ec.message(), "check that the file is readable");
    if (fs::is_directory(status))
      throw Error("cannot read " + data + ": it is a folder, not a file", "fix the ElementDataFile line to name the data file");
    if (!fs::is_regular_file(status))
      throw Error("cannot read " + data + ": it is not a regular file (a device, pipe or socket)",
                  "fix the ElementDataFile line to name the data file");
  }
  std::error_code ec;
  const std::uint64_t size = fs::file_size(d.file, ec);
  if (ec) throw Error("cannot read '" + d.file.string() + "': " + ec.message(), "check that the file is readable");
  if (h.header_size > 0) start = static_cast<std::uint64_t>(h.header_size);  // MetaIO: from the file's start
  if (h.header_size == -1) start = size - std::min(size, h.data_bytes());     // the data ends the file
  d.start = std::min(start, size);
  d.size = size - d.start;
  return d;
}

}  // namespace mf::nodes::io
