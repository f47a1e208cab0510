// The XML part of a VTK XML file (.vtu, .vtp), up to <AppendedData> (VTK's raw data after it is not XML):
// the elements the checks need, their lines, and where each data array's text lies in the file.
#pragma once
#include <cstdint>
#include <filesystem>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mf::nodes::io {

struct VtkXmlElement {
  std::map<std::string, std::string> attributes;
  int line = 0;
  /// The attribute's value, or nullptr.
  const std::string* attribute(const std::string& key) const;
};

struct VtkXmlArray : VtkXmlElement {
  std::string section;  ///< the parent element: Points, Cells, Polys, PointData, CellData, FieldData, ...
  int piece = -1;       ///< index into VtkXmlLayout::pieces; -1: field data outside a piece
  bool has_text = false;
  std::uint64_t text_begin = 0, text_end = 0;  ///< inline data: the bytes of the element's text in the file
};

struct VtkXmlLayout {
  VtkXmlElement file;                     ///< <VTKFile>
  std::vector<VtkXmlElement> pieces;      ///< <Piece>, in file order
  std::vector<VtkXmlArray> arrays;        ///< <DataArray> and <Array>, in file order
  std::optional<VtkXmlElement> appended;  ///< <AppendedData>
  std::uint64_t appended_tag = 0;         ///< byte index of "<AppendedData"
};

/// Reads the file `path` from `in` with expat. Throws mf::Error ("path:line: not a valid VTK XML file:
/// ...") for malformed XML and for elements nested deeper than 32 levels: VTK's files nest 7 (VTKFile,
/// grid, Piece, PointData, DataArray, InformationKey, Value), and VTK's parser takes time quadratic in the
/// depth (minutes for a million levels).
VtkXmlLayout read_vtk_xml_layout(const std::filesystem::path& path, std::istream& in);

}  // namespace mf::nodes::io
