#include "nodes/io/ansys.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <unordered_map>

#include "framework/error.h"
#include "nodes/io/element_order.h"
#include "nodes/io/text_lines.h"

namespace mf::nodes::io {

namespace {

constexpr int kIdWidth = 8, kCoordWidth = 20;  // NWRITE: (I8, 3G20.13)
const char* const kAttributeNames[6] = {"ansys_mat", "ansys_type", "ansys_real", "ansys_secnum", "ansys_esys", "ansys_id"};
const double kAttributeDefaults[5] = {1, 1, 1, 1, 0};

const char* const kNodeHelp = "a .node line is: id x y z, in columns of 8, 20, 20, 20 characters or separated by blanks";
const char* const kElemHelp = "an .elem line is: 8 node ids (columns of 6 or 8 characters, or separated by blanks), then attributes";

// A fixed-width integer field: blanks, then digits, ending at the field's last character.
bool right_aligned_int(std::string_view field, std::int64_t& out) {
  return !field.empty() && field.back() >= '0' && field.back() <= '9' && parse_int(field, out);
}

bool fixed_coordinate(std::string_view line, int i, double& out) {
  std::size_t at = kIdWidth + static_cast<std::size_t>(i) * kCoordWidth;
  std::string_view field = at < line.size() ? line.substr(at, kCoordWidth) : std::string_view();
  if (trim(field).empty()) {  // Fortran reads a blank field as zero
    out = 0;
    return true;
  }
  return parse_double(field, out);
}

// NWRITE's layout: an id right-aligned in 8 columns and coordinate fields of 20 that each hold a number.
bool is_fixed_node_line(std::string_view line) {
  std::int64_t id;
  double x;
  if (line.size() <= kIdWidth + kCoordWidth || !right_aligned_int(line.substr(0, kIdWidth), id)) return false;
  for (int i = 0; i < 3; ++i)
    if (!fixed_coordinate(line, i, x)) return false;
  return true;
}

// The field width of EWRITE's node columns (6 or 8), or 0 for blank-separated lines.
int elem_field_width(std::string_view line) {
  for (int w : {6, 8}) {
    bool ok = line.size() >= static_cast<std::size_t>(8 * w);
    std::int64_t id;
    for (int i = 0; ok && i < 8; ++i) ok = right_aligned_int(line.substr(i * w, w), id);
    if (ok) return w;
  }
  return 0;
}

struct NodeTable {
  std::vector<std::array<double, 3>> points;
  std::unordered_map<std::int64_t, std::int64_t> index_of;
};

NodeTable read_nodes(const std::filesystem::path& path) {
  NodeTable table;
  TextLines lines(path, "ANSYS .node");
  std::string line;
  int fixed = -1;
  std::vector<double> values;
  while (lines.next(line)) {
    if (trim(line).empty()) continue;
    if (fixed < 0) fixed = is_fixed_node_line(line) ? 1 : 0;
    std::int64_t id = 0;
    std::array<double, 3> p{};
    bool ok = true;
    if (fixed) {
      ok = right_aligned_int(std::string_view(line).substr(0, kIdWidth), id);
      for (int i = 0; ok && i < 3; ++i) ok = fixed_coordinate(line, i, p[i]);
    } else {
      auto tokens = split_whitespace(line);
      values.clear();
      ok = !tokens.empty() && parse_int(tokens[0], id) &&
           scan_doubles(std::string_view(line).substr(tokens[0].data() + tokens[0].size() - line.data()), values) &&
           values.size() >= 3;
      if (ok) p = {values[0], values[1], values[2]};
    }
    if (!ok) lines.fail("cannot read the node line '" + quote(line) + "'", kNodeHelp);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      lines.fail("node " + std::to_string(id) + " has a coordinate that is not finite", kNodeHelp);
    if (!table.index_of.emplace(id, static_cast<std::int64_t>(table.points.size())).second)
      lines.fail("node " + std::to_string(id) + " is defined twice", "give every node its own id");
    table.points.push_back(p);
  }
  return table;
}

// Attribute columns after the node ids; blank-separated, but numbers that filled their fixed field
// completely touch their neighbour and are split at the field width.
bool read_attributes(std::string_view rest, int width, std::vector<double>& out) {
  for (auto token : split_whitespace(rest)) {
    std::size_t w = token.size();
    if (width > 0 && token.size() > static_cast<std::size_t>(width) && token.size() % width == 0) w = width;
    for (std::size_t at = 0; at < token.size(); at += w) {
      std::int64_t v;
      if (!parse_int(token.substr(at, w), v)) return false;
      out.push_back(static_cast<double>(v));
    }
  }
  return true;
}

}  // namespace

std::pair<std::filesystem::path, std::filesystem::path> ansys_paths(const std::filesystem::path& path) {
  auto ext = path.extension().string();
  bool upper = !ext.empty() && ext[1] >= 'A' && ext[1] <= 'Z';
  auto node = path, elem = path;
  node.replace_extension(upper ? ".NODE" : ".node");
  elem.replace_extension(upper ? ".ELEM" : ".elem");
  return {node, elem};
}

Mesh read_ansys(const std::filesystem::path& path) {
  auto [node_path, elem_path] = ansys_paths(path);
  std::error_code ec;
  for (const auto& p : {node_path, elem_path})
    if (!std::filesystem::exists(p, ec) && p != path)
      throw Error("cannot open '" + p.string() + "', the other half of the ANSYS mesh '" + path.string() + "': no such file",
                  "an ANSYS-style mesh is a .node file and an .elem file with the same name, side by side");
  NodeTable nodes = read_nodes(node_path);

  Mesh mesh;
  mesh.points = std::move(nodes.points);
  TextLines lines(elem_path, "ANSYS .elem");
  std::string line;
  int width = -1;
  std::size_t n_attributes = 0;
  std::vector<std::vector<double>> attributes;
  std::vector<double> row;
  while (lines.next(line)) {
    if (trim(line).empty()) continue;
    if (width < 0) width = elem_field_width(line);
    std::array<std::int64_t, 8> ids{};
    std::string_view rest;
    bool ok = true;
    if (width > 0) {
      ok = line.size() >= static_cast<std::size_t>(8 * width);
      for (int i = 0; ok && i < 8; ++i) ok = right_aligned_int(std::string_view(line).substr(i * width, width), ids[i]);
      if (ok) rest = std::string_view(line).substr(8 * width);
    } else {
      auto tokens = split_whitespace(line);
      ok = tokens.size() >= 8;
      for (int i = 0; ok && i < 8; ++i) ok = parse_int(tokens[i], ids[i]);
      if (ok) rest = std::string_view(line).substr(tokens[7].data() + tokens[7].size() - line.data());
    }
    row.clear();
    if (!ok || !read_attributes(rest, width, row))
      lines.fail("cannot read the element line '" + quote(line) + "'", kElemHelp);
    if (attributes.empty()) n_attributes = row.size();
    if (row.size() != n_attributes)
      lines.fail("the element has " + std::to_string(row.size()) + " attribute columns but the first one has " +
                     std::to_string(n_attributes),
                 "every .elem line needs the same columns");
    std::array<std::int64_t, 8> indices{};
    for (int i = 0; i < 8; ++i) {
      auto it = nodes.index_of.find(ids[i]);
      if (it == nodes.index_of.end())
        lines.fail("the element refers to node " + std::to_string(ids[i]) + ", which is not in '" + node_path.string() + "'",
                   "the .node and .elem files must come from the same model");
      indices[i] = it->second;
    }
    auto element = from_degenerate_hex(indices);
    if (!element.problem.empty())
      lines.fail("the element " + element.problem, "split it into hexahedra, wedges or tetrahedra");
    mesh.add_cell(element.type, element.nodes);
    attributes.push_back(row);
  }
  for (std::size_t a = 0; a < n_attributes; ++a) {
    DataArray array;
    array.name = n_attributes == 6 ? kAttributeNames[a] : "ansys_column_" + std::to_string(9 + a);
    for (const auto& r : attributes) array.values.push_back(r[a]);
    mesh.cell_data.push_back(std::move(array));
  }
  return mesh;
}

void write_ansys(const Mesh& mesh, const std::filesystem::path& node_path, const std::filesystem::path& elem_path) {
  for (std::size_t c = 0; c < mesh.cell_count(); ++c)
    if (mesh.cell_types[c] == CellType::Triangle || mesh.cell_types[c] == CellType::Quad)
      throw Error("cannot write '" + elem_path.string() + "': element " + std::to_string(c + 1) + " is a " +
                      cell_type_name(mesh.cell_types[c]),
                  "an .elem file holds only hexahedra, wedges and tetrahedra; write a .vtu instead");
  {
    std::FILE* f = std::fopen(node_path.c_str(), "wb");
    if (!f) throw Error("cannot write '" + node_path.string() + "'", "check that the folder is writable");
    const bool fits = mesh.points.size() < 10000000;
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
      const auto& p = mesh.points[i];
      std::fprintf(f, fits ? "%8zu%20.13E%20.13E%20.13E\n" : "%zu %.17E %.17E %.17E\n", i + 1, p[0], p[1], p[2]);
    }
    if (std::fclose(f) != 0) throw Error("cannot write '" + node_path.string() + "'", "check the disk space");
  }
  const DataArray* attrs[6] = {};
  for (const auto& a : mesh.cell_data)
    for (int k = 0; k < 6; ++k)
      if (a.name == kAttributeNames[k] && a.components == 1) attrs[k] = &a;
  std::vector<std::array<std::int64_t, 14>> rows(mesh.cell_count());
  std::int64_t largest = 0;
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    auto hex = to_degenerate_hex(mesh.cell_types[c], mesh.connectivity.data() + mesh.offsets[c]);
    for (int i = 0; i < 8; ++i) rows[c][i] = hex[i] + 1;
    for (int k = 0; k < 6; ++k)
      rows[c][8 + k] = attrs[k] ? std::llround(attrs[k]->values[c])
                                : (k < 5 ? static_cast<std::int64_t>(kAttributeDefaults[k]) : static_cast<std::int64_t>(c + 1));
    for (auto v : rows[c]) largest = std::max(largest, std::abs(v));
  }
  // Columns of 6 (8 for larger ids) keep a blank between numbers; beyond that, plain blanks.
  const char* format = largest < 100000 ? "%6" PRId64 : largest < 10000000 ? "%8" PRId64 : " %" PRId64;
  std::FILE* f = std::fopen(elem_path.c_str(), "wb");
  if (!f) throw Error("cannot write '" + elem_path.string() + "'", "check that the folder is writable");
  for (const auto& r : rows) {
    for (auto v : r) std::fprintf(f, format, v);
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw Error("cannot write '" + elem_path.string() + "'", "check the disk space");
}

}  // namespace mf::nodes::io
