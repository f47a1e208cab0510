// Finite-element meshes (hex/wedge/tet in VTK node order, node and element sets, data arrays) and
// triangle surfaces. A mesh has no frame of its own: its coordinates are whatever the user says (units
// and frame are given at read time); inside graphs they are world mm (RAS) like images.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "framework/value.h"

namespace mf {

/// Cell types use VTK's ids and VTK's node order.
enum class CellType : std::uint8_t { Triangle = 5, Quad = 9, Tetra = 10, Hexahedron = 12, Wedge = 13 };
int cell_node_count(CellType type);
const char* cell_type_name(CellType type);

/// A named data array with `components` values per point or cell.
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

class Mesh final : public Value {
 public:
  static constexpr const char* kTypeName = "mesh";

  std::vector<std::array<double, 3>> points;
  std::vector<CellType> cell_types;
  std::vector<std::int64_t> offsets{0};  ///< cell c uses connectivity[offsets[c] .. offsets[c+1])
  std::vector<std::int64_t> connectivity;  ///< 0-based point indices
  std::map<std::string, std::vector<std::int64_t>> node_sets;     ///< 0-based point indices
  std::map<std::string, std::vector<std::int64_t>> element_sets;  ///< 0-based cell indices
  std::vector<DataArray> point_data, cell_data;

  std::size_t cell_count() const { return cell_types.size(); }
  void add_cell(CellType type, const std::vector<std::int64_t>& nodes);
  /// Throws mf::Error if offsets, connectivity, sets or arrays are inconsistent.
  void validate() const;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

/// A triangle surface (e.g. an isosurface), world mm.
class Surface final : public Value {
 public:
  static constexpr const char* kTypeName = "surface";
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::int64_t, 3>> triangles;

  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override;
  void encode(ByteWriter& out) const override;
  std::string summary() const override;
  static std::shared_ptr<const Value> decode(ByteReader& in);
};

}  // namespace mf
