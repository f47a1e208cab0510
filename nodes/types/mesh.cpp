#include "nodes/types/mesh.h"

#include <sstream>

#include "framework/error.h"

namespace mf {

int cell_node_count(CellType type) {
  switch (type) {
    case CellType::Triangle: return 3;
    case CellType::Quad: return 4;
    case CellType::Tetra: return 4;
    case CellType::Hexahedron: return 8;
    case CellType::Wedge: return 6;
  }
  return 0;
}

const char* cell_type_name(CellType type) {
  switch (type) {
    case CellType::Triangle: return "triangle";
    case CellType::Quad: return "quad";
    case CellType::Tetra: return "tetra";
    case CellType::Hexahedron: return "hexahedron";
    case CellType::Wedge: return "wedge";
  }
  return "unknown";
}

void Mesh::add_cell(CellType type, const std::vector<std::int64_t>& nodes) {
  cell_types.push_back(type);
  connectivity.insert(connectivity.end(), nodes.begin(), nodes.end());
  offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
}

void Mesh::validate() const {
  const auto n_points = static_cast<std::int64_t>(points.size());
  if (offsets.size() != cell_types.size() + 1 || offsets.front() != 0 ||
      offsets.back() != static_cast<std::int64_t>(connectivity.size()))
    throw Error("mesh cell offsets do not match its connectivity", "this is a bug in the reader or node");
  for (std::size_t c = 0; c < cell_types.size(); ++c)
    if (offsets[c + 1] - offsets[c] != cell_node_count(cell_types[c]))
      throw Error("mesh cell " + std::to_string(c) + " (" + cell_type_name(cell_types[c]) + ") has " +
                  std::to_string(offsets[c + 1] - offsets[c]) + " nodes");
  for (auto p : connectivity)
    if (p < 0 || p >= n_points)
      throw Error("mesh connectivity refers to node " + std::to_string(p) + " but the mesh has " +
                  std::to_string(n_points) + " nodes");
  for (const auto& [name, ids] : node_sets)
    for (auto p : ids)
      if (p < 0 || p >= n_points) throw Error("node set '" + name + "' refers to a missing node");
  for (const auto& [name, ids] : element_sets)
    for (auto c : ids)
      if (c < 0 || c >= static_cast<std::int64_t>(cell_count()))
        throw Error("element set '" + name + "' refers to a missing element");
  for (const auto& a : point_data)
    if (a.values.size() != points.size() * a.components)
      throw Error("point data '" + a.name + "' has the wrong length");
  for (const auto& a : cell_data)
    if (a.values.size() != cell_count() * a.components)
      throw Error("cell data '" + a.name + "' has the wrong length");
}

namespace {
void hash_sets(Hasher& h, const std::map<std::string, std::vector<std::int64_t>>& sets) {
  h.u64(sets.size());
  for (const auto& [name, ids] : sets) {
    h.str(name).u64(ids.size());
    h.bytes(ids.data(), ids.size() * sizeof(std::int64_t));
  }
}
void hash_arrays(Hasher& h, const std::vector<DataArray>& arrays) {
  h.u64(arrays.size());
  for (const auto& a : arrays) {
    h.str(a.name).i64(a.components).u64(a.values.size());
    for (double v : a.values) h.f64(v);
  }
}
void encode_sets(ByteWriter& w, const std::map<std::string, std::vector<std::int64_t>>& sets) {
  w.put<std::uint64_t>(sets.size());
  for (const auto& [name, ids] : sets) {
    w.put_str(name);
    w.put_vec(ids);
  }
}
std::map<std::string, std::vector<std::int64_t>> decode_sets(ByteReader& r) {
  std::map<std::string, std::vector<std::int64_t>> sets;
  auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    auto name = r.get_str();
    sets[name] = r.get_vec<std::int64_t>();
  }
  return sets;
}
void encode_arrays(ByteWriter& w, const std::vector<DataArray>& arrays) {
  w.put<std::uint64_t>(arrays.size());
  for (const auto& a : arrays) {
    w.put_str(a.name);
    w.put<std::int32_t>(a.components);
    w.put_vec(a.values);
  }
}
std::vector<DataArray> decode_arrays(ByteReader& r) {
  // The count comes from the bytes: grow one array at a time, so a damaged count fails as "truncated"
  // at the first missing array instead of sizing a vector by it (std::length_error, found by fuzz_mfv).
  const auto n = r.get<std::uint64_t>();
  std::vector<DataArray> arrays;
  for (std::uint64_t i = 0; i < n; ++i) {
    DataArray a;
    a.name = r.get_str();
    a.components = r.get<std::int32_t>();
    a.values = r.get_vec<double>();
    arrays.push_back(std::move(a));
  }
  return arrays;
}
}  // namespace

Digest Mesh::digest() const {
  Hasher h;
  h.str(kTypeName).u64(points.size());
  for (const auto& p : points) h.f64(p[0]).f64(p[1]).f64(p[2]);
  h.u64(cell_types.size()).bytes(cell_types.data(), cell_types.size());
  h.u64(connectivity.size()).bytes(connectivity.data(), connectivity.size() * sizeof(std::int64_t));
  hash_sets(h, node_sets);
  hash_sets(h, element_sets);
  hash_arrays(h, point_data);
  hash_arrays(h, cell_data);
  return h.finish();
}

void Mesh::encode(ByteWriter& w) const {
  w.put_vec(points);
  w.put_vec(cell_types);
  w.put_vec(offsets);
  w.put_vec(connectivity);
  encode_sets(w, node_sets);
  encode_sets(w, element_sets);
  encode_arrays(w, point_data);
  encode_arrays(w, cell_data);
}

std::shared_ptr<const Value> Mesh::decode(ByteReader& r) {
  auto m = std::make_shared<Mesh>();
  m->points = r.get_vec<std::array<double, 3>>();
  m->cell_types = r.get_vec<CellType>();
  m->offsets = r.get_vec<std::int64_t>();
  m->connectivity = r.get_vec<std::int64_t>();
  m->node_sets = decode_sets(r);
  m->element_sets = decode_sets(r);
  m->point_data = decode_arrays(r);
  m->cell_data = decode_arrays(r);
  m->validate();
  return m;
}

std::string Mesh::summary() const {
  std::map<std::string, int> counts;
  for (auto t : cell_types) counts[cell_type_name(t)]++;
  std::ostringstream s;
  s << "mesh " << points.size() << " nodes, " << cell_count() << " elements";
  for (const auto& [name, n] : counts) s << ", " << n << " " << name;
  if (!node_sets.empty()) s << ", " << node_sets.size() << " node sets";
  if (!element_sets.empty()) s << ", " << element_sets.size() << " element sets";
  return s.str();
}

Digest Surface::digest() const {
  Hasher h;
  h.str(kTypeName).u64(points.size());
  for (const auto& p : points) h.f64(p[0]).f64(p[1]).f64(p[2]);
  h.u64(triangles.size()).bytes(triangles.data(), triangles.size() * sizeof(triangles[0]));
  return h.finish();
}

void Surface::encode(ByteWriter& w) const {
  w.put_vec(points);
  w.put_vec(triangles);
}

std::shared_ptr<const Value> Surface::decode(ByteReader& r) {
  auto s = std::make_shared<Surface>();
  s->points = r.get_vec<std::array<double, 3>>();
  s->triangles = r.get_vec<std::array<std::int64_t, 3>>();
  return s;
}

std::string Surface::summary() const {
  return "surface " + std::to_string(points.size()) + " points, " + std::to_string(triangles.size()) + " triangles";
}

}  // namespace mf
