// Hand-written VTK XML files (.vtu, .vtp) for the tests of nodes/io/vtk_xml_check: every encoding VTK
// reads, built array by array so that a test can damage one count, header or value.
#pragma once
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io_test_util.h"

namespace mf::test {

inline std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  auto byte = [&](std::size_t i) { return i < bytes.size() ? static_cast<unsigned char>(bytes[i]) : 0u; };
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
    out += alphabet[v >> 18 & 63];
    out += alphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? alphabet[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[v & 63] : '=';
  }
  return out;
}

struct XmlArray {
  std::string section, name, type;
  int components;
  std::string bytes, text;  // binary values, and the same values as ASCII
};

/// A one-piece VTK XML file of `grid` ("UnstructuredGrid", "PolyData") with the <Piece> attributes
/// `piece` and `arrays` (consecutive arrays of one section share its element), uncompressed: `format`
/// ascii, binary (inline base64) or appended (`encoding` raw or base64), with UInt32 or UInt64 block headers.
inline std::string vtk_xml_file(const std::string& grid, const std::string& piece, const std::vector<XmlArray>& arrays,
                                const std::string& format, const std::string& encoding = "raw", bool header64 = false) {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"" + grid + "\" version=\"1.0\" byte_order=\"LittleEndian\" "
                    "header_type=\"" + std::string(header64 ? "UInt64" : "UInt32") + "\">\n<" + grid + ">\n"
                    "<Piece " + piece + ">\n";
  std::string appended, section;
  for (const auto& a : arrays) {
    if (a.section != section) {
      if (!section.empty()) out += "</" + section + ">\n";
      out += "<" + a.section + ">\n";
      section = a.section;
    }
    std::string block = header64 ? bytes_of(std::vector<std::uint64_t>{a.bytes.size()})
                                 : bytes_of(std::vector<std::uint32_t>{static_cast<std::uint32_t>(a.bytes.size())});
    block += a.bytes;
    out += "<DataArray type=\"" + a.type + "\" Name=\"" + a.name + "\" NumberOfComponents=\"" + std::to_string(a.components) +
           "\" format=\"" + format + "\"";
    if (format == "appended") {
      out += " offset=\"" + std::to_string(appended.size()) + "\"/>\n";
      appended += encoding == "raw" ? block : base64(block);
    } else {
      out += ">\n" + (format == "ascii" ? a.text : base64(block)) + "\n</DataArray>\n";
    }
  }
  out += "</" + section + ">\n</Piece>\n</" + grid + ">\n";
  if (format == "appended") out += "<AppendedData encoding=\"" + encoding + "\">\n_" + appended + "\n</AppendedData>\n";
  return out + "</VTKFile>\n";
}

/// `text` with the first `from` replaced by `to` (which must be there).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

/// The byte where the appended data starts (after the '_').
inline std::size_t appended_start(const std::string& file) { return file.find('_', file.find("<AppendedData")) + 1; }

/// The 1-based line of the first occurrence of `text`.
inline std::string line_of(const std::string& file, const std::string& text) {
  const auto at = file.find(text);
  REQUIRE(at != std::string::npos);
  return std::to_string(std::count(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1);
}

inline void put_u32(std::string& file, std::size_t at, std::uint32_t v) { std::memcpy(&file[at], &v, sizeof v); }

}  // namespace mf::test
