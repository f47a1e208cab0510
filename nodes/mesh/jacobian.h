// Corner Jacobians, scaled Jacobian, Jacobian ratio and volume of linear hex, wedge and tet elements.
#pragma once
#include <array>
#include <span>
#include <vector>

#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

using Point3 = std::array<double, 3>;

/// The corner Jacobian determinants of one element whose corners are in VTK node order: at each corner
/// the determinant of its three edge vectors, taken in the order that makes every determinant positive
/// for a positively oriented element (8 values for a hexahedron, 6 for a wedge, 4 for a tetrahedron;
/// units: length^3). VTK's positive wedge has its (0,1,2) triangle's right-hand normal pointing away
/// from (3,4,5), as vtkWedge's face list and documentation say; hexahedra and tetrahedra have it
/// pointing towards the opposite face. Triangles and quads have no corner Jacobians (count 0).
struct CornerJacobians {
  int count = 0;
  std::array<double, 8> det{};     ///< length^3
  std::array<double, 8> scaled{};  ///< det / product of the three edge lengths, times the reference factor
};
CornerJacobians corner_jacobians(CellType type, std::span<const Point3> corners);

/// For each corner of a volume element, its three neighbours in the order corner_jacobians takes them:
/// corner i's Jacobian is det(p[n[i][0]] - p[i], p[n[i][1]] - p[i], p[n[i][2]] - p[i]). Empty for
/// triangles and quads. For analytic gradients of the corner Jacobians (mesh.repair).
std::span<const int[3]> corner_neighbours(CellType type);

/// Shape measures of one element (Knupp 2000, "Achieving finite element mesh quality via optimization
/// of the Jacobian matrix norm and associated quantities"; Verdict's normalisation).
struct ElementQuality {
  double min_det = 0;          ///< smallest corner Jacobian, length^3
  double max_det = 0;          ///< largest corner Jacobian, length^3
  double scaled_jacobian = 0;  ///< smallest scaled corner Jacobian: 1 for a cube, a regular tet or an
                               ///< equilateral right prism; <= 0 when inverted
  double jacobian_ratio = 0;   ///< min_det / max |det|: 1 for a parallelepiped, negative when inverted
  double volume = 0;           ///< signed, exact for the trilinear/linear shape functions, length^3
};
ElementQuality element_quality(CellType type, std::span<const Point3> corners);

/// Signed volume of one element (Gauss quadrature exact for its shape functions), length^3.
double element_volume(CellType type, std::span<const Point3> corners);

/// Quality of every cell of a mesh, in cell order; triangles and quads get all-zero entries.
std::vector<ElementQuality> mesh_quality(const Mesh& mesh);

/// Whether the cell type is a volume element (has corner Jacobians).
bool is_solid(CellType type);

}  // namespace mf::nodes::mesh
