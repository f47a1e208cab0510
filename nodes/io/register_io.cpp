#include "nodes/io/register_io.h"

#include <cstring>
#include <memory>
#include <span>
#include <string_view>

#include "framework/error.h"
#include "framework/registry.h"
#include "nodes/io/abaqus.h"
#include "nodes/io/csv.h"
#include "nodes/io/ansys.h"
#include "nodes/io/elastix_transform.h"
#include "nodes/io/febio.h"
#include "nodes/io/legacy_vtk.h"
#include "nodes/io/mesh_checks.h"
#include "nodes/io/metaimage.h"
#include "nodes/io/nifti.h"
#include "nodes/io/read_options.h"
#include "nodes/io/stl.h"
#include "nodes/io/vtp.h"
#include "nodes/io/vtu.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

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

// Content sniffers: what a file without a known extension (a git-annex or DataLad symlink's target)
// is read as. They look at the first bytes only; the reader still validates the whole file.
bool has_bytes(std::span<const char> b, std::size_t offset, std::string_view magic) {
  return b.size() >= offset + magic.size() && std::memcmp(b.data() + offset, magic.data(), magic.size()) == 0;
}

// NIfTI-1 single file: "n+1\0" at 344; NIfTI-2: "n+2\0" at 4; gzip (only .nii.gz among our formats).
bool sniff_nifti(std::span<const char> b) {
  using namespace std::string_view_literals;
  return has_bytes(b, 344, "n+1\0"sv) || has_bytes(b, 4, "n+2\0"sv) || has_bytes(b, 0, "\x1f\x8b"sv);
}

// A MetaImage header: a line "ObjectType = ..." or "NDims = ..." among the first.
bool sniff_metaimage(std::span<const char> b) {
  const std::string_view text(b.data(), b.size());
  for (std::size_t at = 0; at < text.size();) {
    auto end = text.find('\n', at);
    std::string_view line = text.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
    line.remove_prefix(std::min(line.find_first_not_of(" \t"), line.size()));
    for (std::string_view key : {"ObjectType", "NDims"})
      if (line.substr(0, key.size()) == key) {
        auto rest = line.substr(key.size());
        rest.remove_prefix(std::min(rest.find_first_not_of(" \t"), rest.size()));
        if (!rest.empty() && rest.front() == '=') return true;
      }
    if (end == std::string_view::npos) break;
    at = end + 1;
  }
  return false;
}

bool sniff_vtk_xml(std::span<const char> b) { return std::string_view(b.data(), b.size()).find("<VTKFile") != std::string_view::npos; }

bool sniff_vtp(std::span<const char> b) {
  const std::string_view text(b.data(), b.size());
  return text.find("<VTKFile") != std::string_view::npos && text.find("PolyData") != std::string_view::npos;
}

bool sniff_legacy_vtk(std::span<const char> b) { return has_bytes(b, 0, "# vtk DataFile"); }

// An elastix TransformParameters file: a "(Transform " line among the first bytes.
bool sniff_elastix(std::span<const char> b) { return std::string_view(b.data(), b.size()).find("(Transform ") != std::string_view::npos; }

struct VolumeFormat {
  std::vector<std::string> extensions;
  Volume (*read)(const fs::path&, const ReadOptions&);
  bool (*sniff)(std::span<const char>);
};

Volume read_nifti_file(const fs::path& path, const ReadOptions&) { return read_nifti(path); }
Volume read_metaimage_file(const fs::path& path, const ReadOptions& options) {
  return read_metaimage(path, allow_outside_data(options, path));
}

const VolumeFormat kNifti{{".nii", ".nii.gz"}, &read_nifti_file, &sniff_nifti};
const VolumeFormat kMetaImage{{".mha", ".mhd"}, &read_metaimage_file, &sniff_metaimage};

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

ValuePtr image_from(Volume v, const fs::path& path, const ReadOptions& options) {
  if (v.components != 1)
    throw TypeMismatch(
        "'" + path.string() + "' holds " + std::to_string(v.components) + " components per voxel, not a scalar image",
        v.components == 3 ? "connect it to an input of type field" : "extract one component first");
  auto image = std::make_shared<Image>();
  image->grid = v.grid;
  scale_grid(image->grid, length_scale(options, path, v.units_to_mm, {"allow_outside_data"}));
  image->data = std::move(v.data);
  return image;
}

ValuePtr field_from(Volume v, const fs::path& path, const ReadOptions& options) {
  if (v.components != 3)
    throw TypeMismatch("'" + path.string() + "' holds " + std::to_string(v.components) +
                           " component(s) per voxel; a displacement field needs 3",
                       v.components == 1 ? "connect it to an input of type image" : "give a 3-component vector file");
  const double s = length_scale(options, path, v.units_to_mm, {"allow_outside_data"});
  auto field = std::make_shared<Field>();
  field->grid = v.grid;
  scale_grid(field->grid, s);
  field->data = std::move(v.data);
  flip_lps_ras(field->data);
  if (s != 1.0)
    for (auto& u : field->data) u = static_cast<float>(u * s);
  return field;
}

// One reader per type and format, so that a file chosen by its content is read by that format.
void add_volume_readers(Registry& r, const std::string& type, ValuePtr (*from)(Volume, const fs::path&, const ReadOptions&)) {
  for (const VolumeFormat* f : {&kNifti, &kMetaImage})
    r.add_reader({type, f->extensions,
                  [f, from](const fs::path& path, const ReadOptions& options, const Context&) {
                    return from(f->read(path, options), path, options);
                  },
                  f->sniff});
}

void write_image(const Value& value, const fs::path& path, const Context&) {
  const auto& image = dynamic_cast<const Image&>(value);
  write_volume({image.grid, 1, image.data}, path);
}

void write_field(const Value& value, const fs::path& path, const Context&) {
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
  bool (*sniff)(std::span<const char>) = nullptr;
};

// Writing to a format that cannot hold everything is allowed, but never silent.
void warn_dropped(const Mesh& mesh, const fs::path& path, const MeshFormat& format, const Context& ctx) {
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
  ctx.log("warning: '" + path.string() + "': the mesh's " + what + " are not written (the format has no place for them)\n"
          "help: write a .vtu to keep them");
}

void write_ansys_pair(const Mesh& mesh, const fs::path& path) {
  auto [node_path, elem_path] = ansys_paths(path);
  write_atomically(node_path, ".node", [&](const fs::path& tmp_node) {
    write_atomically(elem_path, ".elem", [&](const fs::path& tmp_elem) { write_ansys(mesh, tmp_node, tmp_elem); });
  });
}

void add_mesh_format(Registry& r, const MeshFormat& format) {
  r.add_reader({Mesh::kTypeName, format.extensions,
                [format](const fs::path& path, const ReadOptions& options, const Context& ctx) -> ValuePtr {
                  const double scale = length_scale(options, path, 1.0, {"allow_empty"});
                  auto mesh = std::make_shared<Mesh>(format.read(path));
                  if (!allow_empty(options, path)) require_not_empty(*mesh, path);
                  finish_mesh(*mesh, path, scale, ctx);
                  return mesh;
                },
                format.sniff});
  r.add_writer({Mesh::kTypeName, format.extensions, [format](const Value& value, const fs::path& path, const Context& ctx) {
                  const auto& mesh = dynamic_cast<const Mesh&>(value);
                  mesh.validate();
                  warn_dropped(mesh, path, format, ctx);
                  if (format.read == &read_ansys) return write_ansys_pair(mesh, path);
                  write_atomically(path, matched_extension(path, format.extensions),
                                   [&](const fs::path& tmp) { format.write(mesh, tmp); });
                }});
}

ValuePtr read_elastix(const fs::path& path, const ReadOptions& options, const Context& ctx) {
  if (length_scale(options, path) != 1.0)
    throw Error("'" + path.string() + "': the units and scale options do not apply to elastix transform files",
                "elastix transforms are in mm; drop the option");
  return read_elastix_transform(path, ctx);
}

void write_elastix(const Value& value, const fs::path& path, const Context& ctx) {
  write_elastix_transform(dynamic_cast<const Transform&>(value), path, nullptr, ctx);
}

struct SurfaceFormat {
  std::string extension;
  Surface (*read)(const fs::path&);
  void (*write)(const Surface&, const fs::path&);
  bool (*sniff)(std::span<const char>) = nullptr;
};

void add_surface_format(Registry& r, const SurfaceFormat& format) {
  r.add_reader({Surface::kTypeName, {format.extension},
                [format](const fs::path& path, const ReadOptions& options, const Context&) -> ValuePtr {
                  const double scale = length_scale(options, path);
                  auto surface = std::make_shared<Surface>(format.read(path));
                  if (scale != 1.0)
                    for (auto& x : surface->points)
                      for (auto& c : x) c *= scale;
                  return surface;
                },
                format.sniff});
  r.add_writer({Surface::kTypeName, {format.extension}, [format](const Value& value, const fs::path& path, const Context&) {
                  write_atomically(path, format.extension,
                                   [&](const fs::path& tmp) { format.write(dynamic_cast<const Surface&>(value), tmp); });
                }});
}

}  // namespace

void register_io_formats(Registry& r) {
  add_volume_readers(r, Image::kTypeName, &image_from);
  add_volume_readers(r, Field::kTypeName, &field_from);
  r.add_writer({Image::kTypeName, kVolumeExtensions, &write_image});
  r.add_writer({Field::kTypeName, kVolumeExtensions, &write_field});
  r.add_reader({Transform::kTypeName, {".txt"}, &read_elastix, &sniff_elastix});
  r.add_writer({Transform::kTypeName, {".txt"}, &write_elastix});
  add_mesh_format(r, {{".vtu"}, &read_vtu, &write_vtu, true, true, &sniff_vtk_xml});
  add_mesh_format(r, {{".vtk"}, &read_legacy_vtk, &write_legacy_vtk, true, true, &sniff_legacy_vtk});
  add_mesh_format(r, {{".node", ".elem"}, &read_ansys, nullptr, false, false});
  add_mesh_format(r, {{".inp"}, &read_abaqus, &write_abaqus, true, false});
  add_mesh_format(r, {{".feb"}, &read_febio, &write_febio, true, false});
  add_surface_format(r, {".vtp", &read_vtp, &write_vtp, &sniff_vtp});
  add_surface_format(r, {".stl", &read_stl, &write_stl});
  r.add_writer({Table::kTypeName, {".csv"}, [](const Value& value, const fs::path& path, const Context&) {
                  write_atomically(path, ".csv", [&](const fs::path& tmp) { write_table_csv(dynamic_cast<const Table&>(value), tmp); });
                }});
  r.add_writer({Scalars::kTypeName, {".csv"}, [](const Value& value, const fs::path& path, const Context&) {
                  write_atomically(path, ".csv", [&](const fs::path& tmp) { write_scalars_csv(dynamic_cast<const Scalars&>(value), tmp); });
                }});
}

}  // namespace mf
