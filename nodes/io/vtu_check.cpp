#include "nodes/io/vtu_check.h"

#include "nodes/io/vtk_xml_check.h"

namespace mf::nodes::io {

void check_vtu(const std::filesystem::path& path) { check_vtk_xml(path, VtkXmlKind::unstructured_grid); }

}  // namespace mf::nodes::io
