#include "nodes/io/convert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "framework/error.h"
#include "nodes/io/mesh_checks.h"
#include "nodes/io/read_options.h"
#include "nodes/mesh/jacobian.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"

namespace mf::nodes::io {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string triple(const std::array<double, 3>& a, const char* sep) { return num(a[0]) + sep + num(a[1]) + sep + num(a[2]); }

std::string all_extensions(const Registry& registry, const std::string* type) {
  std::vector<std::string> out;
  for (const auto& w : registry.writers())
    if (!type || w.type == *type)
      for (const auto& e : w.extensions)
        if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
  std::string s;
  for (const auto& e : out) s += (s.empty() ? "" : " ") + e;
  return s;
}

void describe_grid(const Grid& g, std::string& s) {
  s += "  dims: " + std::to_string(g.dims[0]) + " x " + std::to_string(g.dims[1]) + " x " + std::to_string(g.dims[2]) + "\n";
  s += "  spacing: " + triple(g.spacing, " x ") + " mm\n";
  s += "  origin: " + triple(g.origin, ", ") + " mm (RAS, centre of voxel 0,0,0)\n";
  s += "  direction: [";
  for (int r = 0; r < 3; ++r)
    s += num(g.direction[3 * r]) + " " + num(g.direction[3 * r + 1]) + " " + num(g.direction[3 * r + 2]) + (r < 2 ? "; " : "");
  s += "] (columns: voxel axes in RAS), axis codes " + axis_codes(g) + "\n";
}

std::string set_list(const std::map<std::string, std::vector<std::int64_t>>& sets) {
  if (sets.empty()) return "none";
  std::string s;
  for (const auto& [name, ids] : sets) s += (s.empty() ? "" : ", ") + name + " (" + std::to_string(ids.size()) + ")";
  return s;
}

std::string array_list(const std::vector<DataArray>& arrays) {
  if (arrays.empty()) return "none";
  std::string s;
  for (const auto& a : arrays) s += (s.empty() ? "" : ", ") + a.name + (a.components > 1 ? " (" + std::to_string(a.components) + ")" : "");
  return s;
}

void describe_mesh(const Mesh& m, std::string& s) {
  std::map<std::string, std::size_t> counts;
  for (auto t : m.cell_types) counts[cell_type_name(t)]++;
  s += "  nodes: " + std::to_string(m.points.size()) + "\n  elements: " + std::to_string(m.cell_count());
  std::string per_type;
  for (const auto& [name, n] : counts) per_type += (per_type.empty() ? "" : ", ") + std::to_string(n) + " " + name;
  s += per_type.empty() ? "\n" : " (" + per_type + ")\n";
  s += "  node sets: " + set_list(m.node_sets) + "\n  element sets: " + set_list(m.element_sets) + "\n";
  s += "  point data: " + array_list(m.point_data) + "\n  cell data: " + array_list(m.cell_data) + "\n";
  if (!m.points.empty()) {
    std::array<double, 3> lo = m.points[0], hi = m.points[0];
    for (const auto& p : m.points)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    s += "  bounding box: [" + num(lo[0]) + ", " + num(hi[0]) + "] x [" + num(lo[1]) + ", " + num(hi[1]) + "] x [" +
         num(lo[2]) + ", " + num(hi[2]) + "]\n";
  }
  auto quality = nodes::mesh::mesh_quality(m);
  double min_det = std::numeric_limits<double>::infinity(), max_det = -min_det, min_sj = min_det, max_sj = -min_det;
  std::size_t solids = 0, inverted = 0;
  for (std::size_t c = 0; c < quality.size(); ++c) {
    if (!nodes::mesh::is_solid(m.cell_types[c])) continue;
    ++solids;
    const auto& q = quality[c];
    min_det = std::min(min_det, q.min_det), max_det = std::max(max_det, q.max_det);
    min_sj = std::min(min_sj, q.scaled_jacobian), max_sj = std::max(max_sj, q.scaled_jacobian);
    if (q.min_det <= 0) ++inverted;
  }
  if (solids > 0) {
    s += "  corner jacobian: min " + num(min_det) + ", max " + num(max_det) + " (length^3)\n";
    s += "  scaled jacobian: min " + num(min_sj) + ", max " + num(max_sj) + "\n";
    s += "  inverted or degenerate elements: " + std::to_string(inverted) + "\n";
  }
}

}  // namespace

std::string axis_codes(const Grid& grid) {
  const char* letters[3] = {"LR", "PA", "IS"};
  std::string out;
  for (int c = 0; c < 3; ++c) {
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::abs(grid.direction[3 * r + c]) > std::abs(grid.direction[3 * best + c])) best = r;
    out += letters[best][grid.direction[3 * best + c] > 0 ? 1 : 0];
  }
  return out;
}

ValuePtr read_any(const Registry& registry, const std::filesystem::path& path, const ReadOptions& options, const Context& ctx) {
  // A reader of another type saying so is expected; the error of the reader for the file's own type
  // (damage, a missing data file) is the one to show.
  std::optional<Error> first_error, first_mismatch;
  for (const FileReader* r : registry.readers_for(path)) {
    try {
      return r->read(path, options, ctx);
    } catch (const TypeMismatch& e) {
      if (!first_mismatch) first_mismatch = e;
    } catch (const Error& e) {
      if (!first_error) first_error = e;
    }
  }
  if (first_error) throw *first_error;
  if (first_mismatch) throw *first_mismatch;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error("cannot open '" + path.string() + "': no such file", "check the path");
  throw Error("no reader for '" + path.string() + "': neither its name nor its content is of a known format",
              readable_formats(registry));
}

void convert_file(const Registry& registry, const std::filesystem::path& in, const std::filesystem::path& out, double scale,
                  const Context& ctx) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw Error("scale " + num(scale) + " is not a positive number", "give a factor such as 1000 (metres to millimetres)");
  ValuePtr value = read_any(registry, in, scale_options(scale), ctx);
  const std::string type(value->type_name());
  const FileWriter* writer = registry.writer_for(type, out);
  if (!writer)
    throw Error("cannot write the " + type + " read from '" + in.string() + "' to '" + out.string() + "'",
                "a " + type + " can be written as: " + all_extensions(registry, &type));
  writer->write(*value, out, ctx);
}

std::string describe_value(const Value& value) {
  std::string s(value.type_name());
  s += "\n";
  if (const auto* image = dynamic_cast<const Image*>(&value)) {
    describe_grid(image->grid, s);
    if (!image->data.empty()) {
      auto [lo, hi] = std::minmax_element(image->data.begin(), image->data.end());
      s += "  value range: [" + num(*lo) + ", " + num(*hi) + "]\n";
    }
  } else if (const auto* field = dynamic_cast<const Field*>(&value)) {
    describe_grid(field->grid, s);
    double largest = 0;
    for (std::size_t v = 0; v + 2 < field->data.size(); v += 3)
      largest = std::max(largest, std::sqrt(double(field->data[v]) * field->data[v] + double(field->data[v + 1]) * field->data[v + 1] +
                                            double(field->data[v + 2]) * field->data[v + 2]));
    s += "  largest displacement: " + num(largest) + " mm\n";
  } else if (const auto* mesh = dynamic_cast<const Mesh*>(&value)) {
    describe_mesh(*mesh, s);
  } else {
    s += "  " + value.summary() + "\n";
  }
  return s;
}

std::string describe_file(const Registry& registry, const std::filesystem::path& path, const Context& ctx) {
  return path.string() + ": " + describe_value(*read_any(registry, path, {}, ctx));
}

}  // namespace mf::nodes::io
