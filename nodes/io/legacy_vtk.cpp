#include "nodes/io/legacy_vtk.h"

#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkUnstructuredGridWriter.h>

#include <fstream>

#include "framework/error.h"
#include "nodes/io/legacy_vtk_check.h"
#include "nodes/io/volume.h"
#include "nodes/io/vtk_grid.h"
#include "nodes/io/vtk_messages.h"

namespace mf::nodes::io {

namespace {

// VTK's own complaint quotes the first line, which for a binary file is a line of garbage.
void require_version_line(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string first(22, '\0');
  in.read(first.data(), static_cast<std::streamsize>(first.size()));
  first.resize(static_cast<std::size_t>(in.gcount()));
  if (first == "# vtk DataFile Version") return;
  throw Error("'" + path.string() + "' is not a legacy VTK file (" +
                  (first.empty() ? std::string("it is empty") : "line 1 does not start with '# vtk DataFile Version'") + ")",
              "a legacy VTK file starts with '# vtk DataFile Version'");
}

}  // namespace

Mesh read_legacy_vtk(const std::filesystem::path& path) {
  require_file(path);
  require_version_line(path);
  const std::string name = path.string();
  VtkMessages messages;
  auto reader = vtkSmartPointer<vtkUnstructuredGridReader>::New();
  messages.watch(reader);
  reader->SetFileName(name.c_str());
  if (!reader->IsFileUnstructuredGrid()) {
    const char* kind = reader->IsFilePolyData()         ? "polydata"
                       : reader->IsFileStructuredPoints() ? "structured points (an image)"
                       : reader->IsFileStructuredGrid()   ? "structured grid"
                       : reader->IsFileRectilinearGrid()  ? "rectilinear grid"
                                                          : nullptr;
    if (kind)
      throw Error("'" + name + "' holds a VTK " + std::string(kind) + ", not an unstructured grid",
                  "convert it to an unstructured grid (ParaView: Append Datasets) or give a mesh file");
    throw Error("'" + name + "' is not a legacy VTK file" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "a legacy VTK file starts with '# vtk DataFile Version'");
  }
  check_legacy_vtk(path);
  reader->ReadAllScalarsOn();
  reader->ReadAllVectorsOn();
  reader->ReadAllFieldsOn();
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  // The legacy reader only warns about short or malformed data, then returns what it got.
  const std::string& problem = messages.failed() ? messages.errors() : messages.warnings();
  if (!problem.empty() || !grid)
    throw Error("cannot read '" + name + "'" + (problem.empty() ? std::string() : ": " + problem),
                "the file is truncated or corrupt; export it again");
  return grid_to_mesh(grid, name);
}

void write_legacy_vtk(const Mesh& mesh, const std::filesystem::path& path) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  mesh_to_grid(mesh, grid);
  VtkMessages messages;
  auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
  messages.watch(writer);
  writer->SetInputData(grid);
  writer->SetFileName(path.c_str());
  writer->SetFileTypeToBinary();
  writer->SetFileVersion(vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2);
  if (writer->Write() != 1 || messages.failed())
    throw Error("cannot write '" + path.string() + "'" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "check the disk space and that the folder is writable");
}

}  // namespace mf::nodes::io
