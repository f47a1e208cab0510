#include "nodes/io/vtk_grid.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellTypes.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include "framework/error.h"

namespace mf::nodes::io {

namespace {

void add_masks(const std::map<std::string, std::vector<std::int64_t>>& sets, std::size_t count, const char* prefix,
               vtkDataSetAttributes* attributes) {
  for (const auto& [name, ids] : sets) {
    auto mask = vtkSmartPointer<vtkUnsignedCharArray>::New();
    mask->SetName((prefix + name).c_str());
    mask->SetNumberOfTuples(static_cast<vtkIdType>(count));
    mask->FillValue(0);
    for (auto i : ids) mask->SetValue(i, 1);
    attributes->AddArray(mask);
  }
}

void add_arrays(const std::vector<DataArray>& arrays, std::size_t count, vtkDataSetAttributes* attributes) {
  for (const auto& a : arrays) {
    auto array = vtkSmartPointer<vtkDoubleArray>::New();
    array->SetName(a.name.c_str());
    array->SetNumberOfComponents(a.components);
    array->SetNumberOfTuples(static_cast<vtkIdType>(count));
    std::copy(a.values.begin(), a.values.end(), array->GetPointer(0));
    attributes->AddArray(array);
  }
}

void read_arrays(vtkDataSetAttributes* attributes, const std::string& prefix, const char* unnamed,
                 std::map<std::string, std::vector<std::int64_t>>& sets, std::vector<DataArray>& arrays) {
  for (int i = 0; i < attributes->GetNumberOfArrays(); ++i) {
    vtkDataArray* array = attributes->GetArray(i);
    if (!array) continue;  // strings and other non-numeric arrays
    std::string name = array->GetName() ? array->GetName() : unnamed + std::to_string(i);
    const vtkIdType n = array->GetNumberOfTuples();
    const int components = array->GetNumberOfComponents();
    if (name.rfind(prefix, 0) == 0 && components == 1) {
      auto& set = sets[name.substr(prefix.size())];
      for (vtkIdType t = 0; t < n; ++t)
        if (array->GetComponent(t, 0) != 0) set.push_back(t);
      continue;
    }
    DataArray a;
    a.name = name;
    a.components = components;
    a.values.reserve(static_cast<std::size_t>(n) * components);
    for (vtkIdType t = 0; t < n; ++t)
      for (int c = 0; c < components; ++c) a.values.push_back(array->GetComponent(t, c));
    arrays.push_back(std::move(a));
  }
}

}  // namespace

void mesh_to_grid(const Mesh& mesh, vtkUnstructuredGrid* grid) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.points.size()));
  for (std::size_t i = 0; i < mesh.points.size(); ++i) points->SetPoint(static_cast<vtkIdType>(i), mesh.points[i].data());
  grid->SetPoints(points);

  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(mesh.offsets.size()));
  for (std::size_t i = 0; i < mesh.offsets.size(); ++i) offsets->SetValue(static_cast<vtkIdType>(i), mesh.offsets[i]);
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(mesh.connectivity.size()));
  for (std::size_t i = 0; i < mesh.connectivity.size(); ++i)
    connectivity->SetValue(static_cast<vtkIdType>(i), mesh.connectivity[i]);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, connectivity);
  auto types = vtkSmartPointer<vtkUnsignedCharArray>::New();
  types->SetNumberOfValues(static_cast<vtkIdType>(mesh.cell_count()));
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    types->SetValue(static_cast<vtkIdType>(c), static_cast<unsigned char>(mesh.cell_types[c]));
  grid->SetCells(types, cells);

  add_arrays(mesh.point_data, mesh.points.size(), grid->GetPointData());
  add_arrays(mesh.cell_data, mesh.cell_count(), grid->GetCellData());
  add_masks(mesh.node_sets, mesh.points.size(), kNodeSetPrefix, grid->GetPointData());
  add_masks(mesh.element_sets, mesh.cell_count(), kElementSetPrefix, grid->GetCellData());
}

Mesh grid_to_mesh(vtkUnstructuredGrid* grid, const std::string& path) {
  Mesh mesh;
  const vtkIdType n_points = grid->GetNumberOfPoints();
  mesh.points.resize(static_cast<std::size_t>(n_points));
  for (vtkIdType i = 0; i < n_points; ++i) grid->GetPoint(i, mesh.points[static_cast<std::size_t>(i)].data());
  auto ids = vtkSmartPointer<vtkIdList>::New();
  std::vector<std::int64_t> nodes;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    const int type = grid->GetCellType(c);
    if (type != VTK_HEXAHEDRON && type != VTK_WEDGE && type != VTK_TETRA && type != VTK_TRIANGLE && type != VTK_QUAD)
      throw Error("'" + path + "': cell " + std::to_string(c + 1) + " is a VTK " + vtkCellTypes::GetClassNameFromTypeId(type) +
                      " (type " + std::to_string(type) + "), which morphflow does not support",
                  "supported cells: hexahedron, wedge, tetra, triangle, quad (linear)");
    grid->GetCellPoints(c, ids);
    nodes.assign(ids->GetPointer(0), ids->GetPointer(0) + ids->GetNumberOfIds());
    mesh.add_cell(static_cast<CellType>(type), nodes);
  }
  read_arrays(grid->GetPointData(), kNodeSetPrefix, "point_array_", mesh.node_sets, mesh.point_data);
  read_arrays(grid->GetCellData(), kElementSetPrefix, "cell_array_", mesh.element_sets, mesh.cell_data);
  return mesh;
}

}  // namespace mf::nodes::io
