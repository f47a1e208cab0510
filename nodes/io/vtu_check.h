// Checks a VTK XML unstructured grid's counts and data block sizes before VTK reads it (vtk_xml_check.h).
#pragma once
#include <filesystem>

namespace mf::nodes::io {

/// check_vtk_xml(path, VtkXmlKind::unstructured_grid): throws mf::Error naming `path`, the line and the
/// array when NumberOfPoints/NumberOfCells, a data array's header or its length do not fit the file, or
/// when what VTK would allocate is above mf::max_memory().
void check_vtu(const std::filesystem::path& path);

}  // namespace mf::nodes::io
