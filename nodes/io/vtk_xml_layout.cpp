#include "nodes/io/vtk_xml_layout.h"

#include <vtk_expat.h>

#include <algorithm>
#include <memory>

#include "framework/error.h"

namespace mf::nodes::io {

namespace {

constexpr std::size_t kMaxDepth = 32;

struct Parser {
  VtkXmlLayout layout;
  XML_Parser parser = nullptr;
  std::vector<std::string> open;  // the names of the open elements
  int open_array = -1;            // the array whose text is being read
  int too_deep_at = 0;            // the line of an element nested deeper than kMaxDepth

  std::uint64_t byte_index() const { return static_cast<std::uint64_t>(std::max<XML_Index>(0, XML_GetCurrentByteIndex(parser))); }

  // Text after a nested element (e.g. <InformationKey>) is not the array's data.
  void close_text() {
    if (open_array < 0) return;
    auto& a = layout.arrays[static_cast<std::size_t>(open_array)];
    if (a.has_text) a.text_end = byte_index();
    open_array = -1;
  }
};

void on_start(void* data, const XML_Char* name, const XML_Char** attributes) {
  auto& p = *static_cast<Parser*>(data);
  VtkXmlElement e;
  e.line = static_cast<int>(XML_GetCurrentLineNumber(p.parser));
  if (p.open.size() == kMaxDepth) {
    p.too_deep_at = e.line;
    XML_StopParser(p.parser, XML_FALSE);
    return;
  }
  for (int i = 0; attributes[i]; i += 2) e.attributes[attributes[i]] = attributes[i + 1];
  const std::string n = name;
  p.close_text();
  auto& l = p.layout;
  if (n == "VTKFile") {
    l.file = e;
  } else if (n == "Piece") {
    l.pieces.push_back(e);
  } else if ((n == "DataArray" || n == "Array") && !p.open.empty()) {
    VtkXmlArray a;
    static_cast<VtkXmlElement&>(a) = e;
    a.section = p.open.back();
    if (std::find(p.open.begin(), p.open.end(), "Piece") != p.open.end()) a.piece = static_cast<int>(l.pieces.size()) - 1;
    l.arrays.push_back(std::move(a));
    p.open_array = static_cast<int>(l.arrays.size()) - 1;
  } else if (n == "AppendedData") {
    l.appended = e;
    l.appended_tag = p.byte_index();
    XML_StopParser(p.parser, XML_FALSE);
  }
  p.open.push_back(n);
}

void on_end(void* data, const XML_Char*) {
  auto& p = *static_cast<Parser*>(data);
  p.close_text();
  if (!p.open.empty()) p.open.pop_back();
}

void on_text(void* data, const XML_Char*, int) {
  auto& p = *static_cast<Parser*>(data);
  if (p.open_array < 0) return;
  auto& a = p.layout.arrays[static_cast<std::size_t>(p.open_array)];
  if (!a.has_text) {
    a.has_text = true;
    a.text_begin = p.byte_index();
  }
}

}  // namespace

const std::string* VtkXmlElement::attribute(const std::string& key) const {
  auto it = attributes.find(key);
  return it == attributes.end() ? nullptr : &it->second;
}

VtkXmlLayout read_vtk_xml_layout(const std::filesystem::path& path, std::istream& in) {
  Parser p;
  p.parser = XML_ParserCreate(nullptr);
  std::unique_ptr<std::remove_pointer_t<XML_Parser>, void (*)(XML_Parser)> guard(p.parser, XML_ParserFree);
  XML_SetUserData(p.parser, &p);
  XML_SetElementHandler(p.parser, on_start, on_end);
  XML_SetCharacterDataHandler(p.parser, on_text);
  const char* const help = "the file is truncated or corrupt; export it again";
  std::vector<char> chunk(1 << 20);
  for (bool last = false; !last;) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    last = !in;
    if (XML_Parse(p.parser, chunk.data(), static_cast<int>(in.gcount()), last) != XML_STATUS_ERROR) continue;
    if (p.too_deep_at)
      throw Error(path.string() + ":" + std::to_string(p.too_deep_at) + ": not a valid VTK XML file: elements nested deeper than " +
                      std::to_string(kMaxDepth) + " levels",
                  help);
    if (XML_GetErrorCode(p.parser) == XML_ERROR_ABORTED) break;  // stopped at <AppendedData>
    throw Error(path.string() + ":" + std::to_string(XML_GetCurrentLineNumber(p.parser)) +
                    ": not a valid VTK XML file: malformed XML: " + XML_ErrorString(XML_GetErrorCode(p.parser)),
                help);
  }
  in.clear();
  return std::move(p.layout);
}

}  // namespace mf::nodes::io
