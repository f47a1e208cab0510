#include "nodes/io/vtu.h"

#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "framework/error.h"
#include "nodes/io/volume.h"
#include "nodes/io/vtk_grid.h"
#include "nodes/io/vtk_messages.h"
#include "nodes/io/vtk_xml_write.h"
#include "nodes/io/vtu_check.h"

namespace mf::nodes::io {

Mesh read_vtu(const std::filesystem::path& path) {
  require_file(path);
  const std::string name = path.string();
  VtkMessages messages;
  auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  messages.watch(reader);
  if (!reader->CanReadFile(name.c_str()))
    throw Error("'" + name + "' is not a VTK XML unstructured grid", "give a .vtu file (ParaView: Save Data as .vtu)");
  check_vtu(path);
  reader->SetFileName(name.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (messages.failed() || !grid)
    throw Error("cannot read '" + name + "'" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "the file is truncated or corrupt; export it again");
  return grid_to_mesh(grid, name);
}

void write_vtu(const Mesh& mesh, const std::filesystem::path& path) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  mesh_to_grid(mesh, grid);
  write_vtk_xml(vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New(), grid, path);
}

}  // namespace mf::nodes::io
