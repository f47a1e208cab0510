#include "nodes/io/register_io.h"

#include <iostream>
#include <memory>

#include "framework/error.h"
#include "framework/registry.h"
#include "nodes/io/abaqus.h"
#include "nodes/io/ansys.h"
#include "nodes/io/febio.h"
#include "nodes/io/legacy_vtk.h"
#include "nodes/io/mesh_checks.h"
#include "nodes/io/metaimage.h"
#include "nodes/io/nifti.h"
#include "nodes/io/read_options.h"
#include "nodes/io/vtu.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"

namespace mf {

namespace {

using namespace nodes::io;
namespace fs = std::filesystem;

const std::vector<std::string> kVolumeExtensions = {".nii", ".nii.gz", ".mha", ".mhd"};

bool is_nifti(const fs::path& path) { return path_has_extension(path, ".nii") || path_has_extension(path, ".nii.gz"); }

std::string matched_extension(const fs::path& path, const std::vector<std::string>& extensions) {
  std::string best;
  for (const auto& e : extensions)
    if (path_has_extension(path, e) && e.size() > best.size()) best = e;
  return best;
}

Volume read_volume(const fs::path& path) { return is_nifti(path) ? read_nifti(path) : read_metaimage(path); }

void write_volume(const Volume& v, const fs::path& path) {
  const std::string ext = matched_extension(path, kVolumeExtensions);
  if (ext == ".mhd") {
    // Header and data both complete or neither: the .raw is renamed into place before the .mhd.
    const fs::path raw = raw_path_for(path);
    write_atomically(path, ext, [&](const fs::path& tmp_header) {
      write_atomically(raw, ".raw", [&](const fs::path& tmp_raw) {
        write_metaimage(v, tmp_header, tmp_raw, raw.filename().string());
      });
    });
    return;
  }
  write_atomically(path, ext, [&](const fs::path& tmp) {
    if (is_nifti(path)) write_nifti(v, tmp);
    else write_metaimage(v, tmp);
  });
}

void scale_grid(Grid& grid, double s) {
  for (auto& x : grid.spacing) x *= s;
  for (auto& x : grid.origin) x *= s;
}

// Field files hold LPS vector components (ITK, elastix, ANTs); memory holds RAS.
void flip_lps_ras(std::vector<float>& data) {
  for (std::size_t v = 0; v + 2 < data.size(); v += 3) {
    data[v] = -data[v];
    data[v + 1] = -data[v + 1];
  }
}

ValuePtr read_image(const fs::path& path, const ReadOptions& options) {
  Volume v = read_volume(path);
  if (v.components != 1)
    throw Error("'" + path.string() + "' holds " + std::to_string(v.components) + " components per voxel, not a scalar image",
                v.components == 3 ? "connect it to an input of type field" : "extract one component first");
  auto image = std::make_shared<Image>();
  image->grid = v.grid;
  scale_grid(image->grid, length_scale(options, path, v.units_to_mm));
  image->data = std::move(v.data);
  return image;
}

ValuePtr read_field(const fs::path& path, const ReadOptions& options) {
  Volume v = read_volume(path);
  if (v.components != 3)
    throw Error("'" + path.string() + "' holds " + std::to_string(v.components) +
                    " component(s) per voxel; a displacement field needs 3",
                v.components == 1 ? "connect it to an input of type image" : "give a 3-component vector file");
  const double s = length_scale(options, path, v.units_to_mm);
  auto field = std::make_shared<Field>();
  field->grid = v.grid;
  scale_grid(field->grid, s);
  field->data = std::move(v.data);
  flip_lps_ras(field->data);
  if (s != 1.0)
    for (auto& u : field->data) u = static_cast<float>(u * s);
  return field;
}

void write_image(const Value& value, const fs::path& path) {
  const auto& image = dynamic_cast<const Image&>(value);
  write_volume({image.grid, 1, image.data}, path);
}

void write_field(const Value& value, const fs::path& path) {
  const auto& field = dynamic_cast<const Field&>(value);
  Volume v{field.grid, 3, field.data};
  flip_lps_ras(v.data);
  write_volume(v, path);
}

struct MeshFormat {
  std::vector<std::string> extensions;
  Mesh (*read)(const fs::path&);
  void (*write)(const Mesh&, const fs::path&);
  bool keeps_sets = true;
  bool keeps_data = true;  // false: only ANSYS's own ansys_* cell data (if any) is kept
};

// Writing to a format that cannot hold everything is allowed, but never silent.
void warn_dropped(const Mesh& mesh, const fs::path& path, const MeshFormat& format) {
  std::vector<std::string> dropped;
  if (!format.keeps_sets && (!mesh.node_sets.empty() || !mesh.element_sets.empty())) dropped.push_back("node and element sets");
  if (!format.keeps_data && !mesh.point_data.empty()) dropped.push_back("point data");
  if (!format.keeps_data)
    for (const auto& a : mesh.cell_data)
      if (a.name.rfind("ansys_", 0) != 0 || format.read != &read_ansys) {
        dropped.push_back("cell data");
        break;
      }
  if (dropped.empty()) return;
  std::string what;
  for (std::size_t i = 0; i < dropped.size(); ++i) what += (i ? (i + 1 == dropped.size() ? " and " : ", ") : "") + dropped[i];
  std::cerr << "warning: '" << path.string() << "': the mesh's " << what << " are not written (the format has no place for them)\n"
            << "help: write a .vtu to keep them\n" << std::flush;
}

void write_ansys_pair(const Mesh& mesh, const fs::path& path) {
  auto [node_path, elem_path] = ansys_paths(path);
  write_atomically(node_path, ".node", [&](const fs::path& tmp_node) {
    write_atomically(elem_path, ".elem", [&](const fs::path& tmp_elem) { write_ansys(mesh, tmp_node, tmp_elem); });
  });
}

void add_mesh_format(Registry& r, const MeshFormat& format) {
  r.add_reader({Mesh::kTypeName, format.extensions, [format](const fs::path& path, const ReadOptions& options) -> ValuePtr {
                  const double scale = length_scale(options, path, 1.0, {"allow_empty"});
                  auto mesh = std::make_shared<Mesh>(format.read(path));
                  if (!allow_empty(options, path)) require_not_empty(*mesh, path);
                  finish_mesh(*mesh, path, scale);
                  return mesh;
                }});
  r.add_writer({Mesh::kTypeName, format.extensions, [format](const Value& value, const fs::path& path) {
                  const auto& mesh = dynamic_cast<const Mesh&>(value);
                  mesh.validate();
                  warn_dropped(mesh, path, format);
                  if (format.read == &read_ansys) return write_ansys_pair(mesh, path);
                  write_atomically(path, matched_extension(path, format.extensions),
                                   [&](const fs::path& tmp) { format.write(mesh, tmp); });
                }});
}

}  // namespace

void register_io_formats(Registry& r) {
  r.add_reader({Image::kTypeName, kVolumeExtensions, &read_image});
  r.add_reader({Field::kTypeName, kVolumeExtensions, &read_field});
  r.add_writer({Image::kTypeName, kVolumeExtensions, &write_image});
  r.add_writer({Field::kTypeName, kVolumeExtensions, &write_field});
  add_mesh_format(r, {{".vtu"}, &read_vtu, &write_vtu});
  add_mesh_format(r, {{".vtk"}, &read_legacy_vtk, &write_legacy_vtk});
  add_mesh_format(r, {{".node", ".elem"}, &read_ansys, nullptr, false, false});
  add_mesh_format(r, {{".inp"}, &read_abaqus, &write_abaqus, true, false});
  add_mesh_format(r, {{".feb"}, &read_febio, &write_febio, true, false});
}

}  // namespace mf
