#include "nodes/io/nifti.h"

#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNIFTIImageHeader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNIFTIImageWriter.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>

#include <cmath>
#include <cstring>

#include "framework/error.h"
#include "nodes/io/nifti_header.h"
#include "nodes/io/vtk_messages.h"

namespace mf::nodes::io {

namespace {

constexpr int kIntentVector = 1007;  // NIFTI_INTENT_VECTOR
constexpr int kUnitsMm = 2;          // NIFTI_UNITS_MM
constexpr int kUnitsSec = 8;         // NIFTI_UNITS_SEC

template <class T>
void copy_scaled(const T* in, std::size_t n, double slope, double inter, float* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(slope * static_cast<double>(in[i]) + inter);
}

double units_to_mm(int xyzt_units) {
  switch (xyzt_units & 0x07) {
    case 1: return 1000.0;  // NIFTI_UNITS_METER
    case 3: return 0.001;   // NIFTI_UNITS_MICRON
    default: return 1.0;    // mm, or unknown (which every tool reads as mm)
  }
}

// The header was checked by read_nifti_header, so VTK sees only files whose sizes it can handle.
Volume read_checked_nifti(const std::filesystem::path& path, const NiftiLayout& layout) {
  const std::string name = path.string();
  VtkMessages messages;
  auto reader = vtkSmartPointer<vtkNIFTIImageReader>::New();
  messages.watch(reader);
  reader->SetFileName(name.c_str());
  reader->UpdateInformation();
  if (messages.failed())
    throw Error("cannot read the NIfTI header of '" + name + "': " + messages.errors(),
                "the file is damaged or not NIfTI; export it again");
  auto* hdr = reader->GetNIFTIHeader();

  reader->Update();
  vtkImageData* image = reader->GetOutput();
  vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
  if (reader->GetErrorCode() == vtkErrorCode::PrematureEndOfFileError)
    throw Error("'" + name + "' is truncated: its voxel data ends before the " + std::to_string(layout.data_bytes) +
                    " bytes its header implies",
                "the file is incomplete; copy or download it again");
  if (messages.failed() || reader->GetErrorCode() != 0 || !scalars)
    throw Error("cannot read the voxel data of '" + name + "'" +
                    (messages.failed() ? ": " + messages.errors() : std::string()),
                "the file is truncated or corrupt; export or download it again");

  Volume v;
  int ext[6];
  image->GetExtent(ext);
  const std::array<std::int64_t, 3> dims{ext[1] - ext[0] + 1, ext[3] - ext[2] + 1, ext[5] - ext[4] + 1};
  v.components = scalars->GetNumberOfComponents();
  const auto n = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]) * v.components;
  if (static_cast<std::size_t>(scalars->GetNumberOfValues()) != n)
    throw Error("'" + name + "' holds " + std::to_string(scalars->GetNumberOfValues()) + " values, expected " +
                    std::to_string(n),
                "the file is truncated or corrupt; export or download it again");
  v.data.resize(n);
  double slope = reader->GetRescaleSlope(), inter = reader->GetRescaleIntercept();
  if (!(slope != 0) || !std::isfinite(slope) || !std::isfinite(inter)) slope = 1, inter = 0;
  switch (scalars->GetDataType()) {
    vtkTemplateMacro(copy_scaled(static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), n, slope, inter, v.data.data()));
    default:
      throw Error("'" + name + "' has an unsupported voxel type (" + scalars->GetDataTypeAsString() + ")",
                  "convert it to an integer or floating-point type");
  }

  // VTK maps its voxel (I,J,K) to M * (origin + spacing .* (I,J,K)), M being the sform or qform with
  // pixdim factored out; with qfac = -1 its K runs backwards through the file's slices.
  vtkMatrix4x4* m = nullptr;
  if (hdr->GetSFormCode() > 0) m = reader->GetSFormMatrix();
  if (!m && hdr->GetQFormCode() > 0) m = reader->GetQFormMatrix();
  double sp[3], org[3];
  image->GetSpacing(sp);
  image->GetOrigin(org);
  double affine[3][4] = {};
  for (int r = 0; r < 3; ++r) {
    double row_origin = m ? m->GetElement(r, 3) : 0.0;
    for (int c = 0; c < 3; ++c) {
      double mrc = m ? m->GetElement(r, c) : (r == c ? 1.0 : 0.0);
      affine[r][c] = mrc * sp[c];
      row_origin += mrc * (org[c] + sp[c] * ext[2 * c]);
    }
    affine[r][3] = row_origin;
  }
  v.grid = grid_from_affine(dims, affine, name);
  if (reader->GetQFac() < 0) {
    reverse_slice_data(v.grid, v.components, v.data);
    v.grid = reverse_slices(v.grid);
  }
  v.units_to_mm = units_to_mm(hdr->GetXYZTUnits());
  return v;
}

}  // namespace

Volume read_nifti(const std::filesystem::path& path) {
  const NiftiLayout layout = read_nifti_header(path);
  try {
    return read_checked_nifti(path, layout);
  } catch (const std::bad_alloc&) {
    throw out_of_memory(path);
  } catch (const std::length_error&) {
    throw out_of_memory(path);
  }
}

void write_nifti(const Volume& volume, const std::filesystem::path& path) {
  const std::string name = path.string();
  const Grid& grid = volume.grid;
  const auto n = static_cast<std::size_t>(grid.voxel_count()) * volume.components;
  if (volume.data.size() != n)
    throw Error("cannot write '" + name + "': the volume has " + std::to_string(volume.data.size()) +
                    " values for " + grid.describe(),
                "this is a bug in the node that made it");
  // VTK needs right-handed voxel axes; a left-handed grid goes in slice-reversed and the writer's
  // qfac = -1 reverses it back, so the file keeps the in-memory voxel order.
  const bool left_handed = direction_determinant(grid) < 0;
  const Grid vtk_grid = left_handed ? reverse_slices(grid) : grid;

  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(static_cast<int>(grid.dims[0]), static_cast<int>(grid.dims[1]), static_cast<int>(grid.dims[2]));
  image->SetSpacing(grid.spacing.data());
  image->SetOrigin(0, 0, 0);
  auto array = vtkSmartPointer<vtkFloatArray>::New();
  array->SetNumberOfComponents(volume.components);
  array->SetNumberOfTuples(grid.voxel_count());
  float* out = array->GetPointer(0);
  std::memcpy(out, volume.data.data(), n * sizeof(float));
  if (left_handed) {
    std::vector<float> reversed(volume.data);
    reverse_slice_data(grid, volume.components, reversed);
    std::memcpy(out, reversed.data(), n * sizeof(float));
  }
  image->GetPointData()->SetScalars(array);

  auto m = vtkSmartPointer<vtkMatrix4x4>::New();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m->SetElement(r, c, vtk_grid.direction[3 * r + c]);
    m->SetElement(r, 3, vtk_grid.origin[r]);
  }
  auto hdr = vtkSmartPointer<vtkNIFTIImageHeader>::New();
  hdr->SetXYZTUnits(kUnitsMm | kUnitsSec);
  if (volume.components == 3) hdr->SetIntentCode(kIntentVector);
  hdr->SetDescrip("morphflow");

  VtkMessages messages;
  auto writer = vtkSmartPointer<vtkNIFTIImageWriter>::New();
  messages.watch(writer);
  writer->SetInputData(image);
  writer->SetNIFTIHeader(hdr);
  writer->SetSFormMatrix(m);
  if (is_orthonormal(vtk_grid, 1e-4)) writer->SetQFormMatrix(m);  // float32 headers round a little
  if (left_handed) writer->SetQFac(-1.0);
  writer->SetFileName(name.c_str());
  writer->Write();
  if (messages.failed() || writer->GetErrorCode() != 0)
    throw Error("cannot write '" + name + "'" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "check the disk space and that the folder is writable");
}

}  // namespace mf::nodes::io
