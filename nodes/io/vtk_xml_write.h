// Writing a VTK XML file (.vtu, .vtp) the one way both writers do.
#pragma once
#include <filesystem>

class vtkDataObject;
class vtkXMLWriter;

namespace mf::nodes::io {

/// Writes `data` with `writer` to `path`: appended raw binary, zlib-compressed; VTK's errors become an
/// Error naming the file.
void write_vtk_xml(vtkXMLWriter* writer, vtkDataObject* data, const std::filesystem::path& path);

}  // namespace mf::nodes::io
