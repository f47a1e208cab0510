// File formats for images, displacement fields and meshes, registered as readers and writers.
#pragma once

namespace mf {
class Registry;
/// Adds the readers and writers: image and field as .nii, .nii.gz, .mha, .mhd (vector components of
/// field files in LPS, as ITK and elastix write them); mesh as .vtu, .vtk, .node/.elem, .inp, .feb; surface as .vtp, .stl; tables and
/// scalars written as .csv.
/// Readers take the options "units" and "scale" (see nodes/io/read_options.h).
void register_io_formats(Registry& registry);
}  // namespace mf
