// NIfTI volumes (.nii, .nii.gz; NIfTI-1 and -2) through VTK's reader and writer, in the RAS mm world frame.
#pragma once
#include <filesystem>

#include "nodes/io/volume.h"

namespace mf::nodes::io {

/// Reads a 2D or 3D NIfTI volume of any voxel type (scl_slope/scl_inter applied) into float32, in the
/// file's voxel order (voxel (i,j,k) is nibabel's data[i,j,k]). Geometry: the sform if sform_code > 0,
/// else the qform if qform_code > 0, else pixdim alone (NIfTI method 1); lengths as stored, with
/// `units_to_mm` from xyzt_units. A 5D file with dim[5] components (e.g. intent vector) gives that
/// many components. The header is checked first (read_nifti_header: types, sizes, the memory limit,
/// the file's length), so VTK never sees a file it would crash on or allocate too much for. Throws
/// mf::Error for a missing file, a corrupt or unsupported header, truncated data, more than 3 spatial
/// dimensions or a 4th (time) dimension longer than 1; never std::bad_alloc.
Volume read_nifti(const std::filesystem::path& path);

/// Writes float32 data with both sform and (when the direction is orthonormal) qform, qfac = -1 for a
/// left-handed grid so that the file keeps the in-memory voxel order, xyzt_units = mm, and intent
/// vector (dim[5] = 3) for 3 components. Compressed when the path ends in .gz.
void write_nifti(const Volume& volume, const std::filesystem::path& path);

}  // namespace mf::nodes::io
