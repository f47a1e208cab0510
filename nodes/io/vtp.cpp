#include "nodes/io/vtp.h"

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkDoubleArray.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "framework/error.h"
#include "nodes/io/volume.h"
#include "nodes/io/vtk_messages.h"
#include "nodes/io/vtk_xml_write.h"
#include "nodes/io/vtk_xml_check.h"

namespace mf::nodes::io {

namespace {

// The triangles of a cell array's polygons (or strips): n - 2 per cell of n points.
std::size_t triangle_count(vtkCellArray* cells) {
  std::size_t n = 0;
  if (!cells) return n;
  for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c)
    n += static_cast<std::size_t>(std::max<vtkIdType>(cells->GetCellSize(c) - 2, 0));
  return n;
}

void add_polygons(vtkCellArray* cells, Surface& s, bool strips) {
  if (!cells) return;
  auto it = vtk::TakeSmartPointer(cells->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    for (vtkIdType i = 2; i < n; ++i) {
      if (!strips) s.triangles.push_back({ids[0], ids[i - 1], ids[i]});
      else if (i % 2 == 0) s.triangles.push_back({ids[i - 2], ids[i - 1], ids[i]});
      else s.triangles.push_back({ids[i - 1], ids[i - 2], ids[i]});  // every other strip triangle is reversed
    }
  }
}

}  // namespace

Surface read_vtp(const std::filesystem::path& path) {
  require_file(path);
  const std::string name = path.string();
  VtkMessages messages;
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  messages.watch(reader);
  if (!reader->CanReadFile(name.c_str()))
    throw Error("'" + name + "' is not a VTK XML poly data file", "give a .vtp file (ParaView: Save Data as .vtp)");
  check_vtk_xml(path, VtkXmlKind::poly_data);
  reader->SetFileName(name.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  if (messages.failed() || !poly)
    throw Error("cannot read '" + name + "'" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "the file is truncated or corrupt; export it again");
  Surface s;
  const vtkIdType n = poly->GetNumberOfPoints();
  s.points.resize(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    auto& x = s.points[static_cast<std::size_t>(i)];
    poly->GetPoint(i, x.data());
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) {
      std::ostringstream point;
      point << x[0] << " " << x[1] << " " << x[2];
      throw Error("'" + name + "': point " + std::to_string(i) + " has a coordinate that is not finite (" + point.str() + ")",
                  "the file is corrupt; export it again");
    }
  }
  s.triangles.reserve(triangle_count(poly->GetPolys()) + triangle_count(poly->GetStrips()));
  add_polygons(poly->GetPolys(), s, false);
  add_polygons(poly->GetStrips(), s, true);
  if (s.triangles.empty())
    throw Error("'" + name + "' has no polygons (" + std::to_string(poly->GetNumberOfCells()) + " vertex or line cells)",
                "give a surface file: triangles, polygons or triangle strips");
  for (const auto& t : s.triangles)
    for (const auto v : t)
      if (v < 0 || v >= n)
        throw Error("'" + name + "' has a polygon using point " + std::to_string(v) + " of " + std::to_string(n),
                    "the file is corrupt; export it again");
  return s;
}

void write_vtp(const Surface& surface, const std::filesystem::path& path) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(surface.points.size()));
  for (std::size_t i = 0; i < surface.points.size(); ++i) points->SetPoint(static_cast<vtkIdType>(i), surface.points[i].data());
  poly->SetPoints(points);
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->AllocateExact(static_cast<vtkIdType>(surface.triangles.size()), 3 * static_cast<vtkIdType>(surface.triangles.size()));
  for (const auto& t : surface.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  poly->SetPolys(polys);
  write_vtk_xml(vtkSmartPointer<vtkXMLPolyDataWriter>::New(), poly, path);
}

}  // namespace mf::nodes::io
