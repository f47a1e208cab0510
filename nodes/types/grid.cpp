#include "nodes/types/grid.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "framework/error.h"

namespace mf {

std::array<double, 3> Grid::to_world(const std::array<double, 3>& ijk) const {
  std::array<double, 3> out = origin;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[r] += direction[3 * r + c] * spacing[c] * ijk[c];
  return out;
}

std::array<double, 3> Grid::to_index(const std::array<double, 3>& xyz) const {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = direction[3 * r + c] * spacing[c];
  Eigen::Vector3d d(xyz[0] - origin[0], xyz[1] - origin[1], xyz[2] - origin[2]);
  Eigen::Vector3d ijk = m.inverse() * d;
  return {ijk[0], ijk[1], ijk[2]};
}

bool Grid::same_geometry(const Grid& o, double tol) const {
  if (dims != o.dims) return false;
  for (int i = 0; i < 3; ++i)
    if (std::abs(spacing[i] - o.spacing[i]) > tol || std::abs(origin[i] - o.origin[i]) > tol) return false;
  return same_orientation(o, tol);
}

bool Grid::same_orientation(const Grid& o, double tol) const {
  for (int i = 0; i < 9; ++i)
    if (std::abs(direction[i] - o.direction[i]) > tol) return false;
  return true;
}

void Grid::hash(Hasher& h) const {
  for (auto d : dims) h.i64(d);
  for (auto s : spacing) h.f64(s);
  for (auto o : origin) h.f64(o);
  for (auto d : direction) h.f64(d);
}

void Grid::encode(ByteWriter& w) const {
  w.put(dims);
  w.put(spacing);
  w.put(origin);
  w.put(direction);
}

Grid Grid::decode(ByteReader& r) {
  Grid g;
  g.dims = r.get<decltype(g.dims)>();
  g.spacing = r.get<decltype(g.spacing)>();
  g.origin = r.get<decltype(g.origin)>();
  g.direction = r.get<decltype(g.direction)>();
  // A damaged or hostile value must not reach voxel_count(), whose product would overflow.
  std::uint64_t voxels = 1;
  for (auto d : g.dims)
    if (d < 0 || __builtin_mul_overflow(voxels, static_cast<std::uint64_t>(d), &voxels) || voxels > (std::uint64_t{1} << 48))
      throw Error("an encoded grid has impossible dimensions " + std::to_string(g.dims[0]) + " x " + std::to_string(g.dims[1]) +
                      " x " + std::to_string(g.dims[2]),
                  "the value is damaged; recompute it or export the file again");
  return g;
}

std::string Grid::describe() const {
  std::ostringstream s;
  s << dims[0] << "x" << dims[1] << "x" << dims[2] << " @ " << spacing[0] << "x" << spacing[1] << "x"
    << spacing[2] << " mm";
  return s.str();
}

namespace {

// Which part of two different grids differs: describe() shows dims and spacing, so origins are given.
std::string what_differs(const Grid& a, const Grid& b, double tolerance) {
  if (a.dims != b.dims) return "the dims differ";
  Grid t = a;
  t.spacing = b.spacing;
  if (!t.same_geometry(a, tolerance)) return "the spacings differ";
  t.origin = b.origin;
  if (t.same_geometry(a, tolerance)) return "the directions differ";
  std::ostringstream s;
  s << "the origins differ (" << a.origin[0] << ", " << a.origin[1] << ", " << a.origin[2] << " vs " << b.origin[0]
    << ", " << b.origin[1] << ", " << b.origin[2] << " mm)";
  return s.str();
}

}  // namespace

void require_same_grid(const Grid& a, const Grid& b, std::string_view what_a, std::string_view what_b) {
  constexpr double kTolerance = 1e-4;
  if (a.same_geometry(b, kTolerance)) return;
  const std::string na(what_a), nb(what_b);
  throw Error(na + " (" + a.describe() + ") is not on the grid of " + nb + " (" + b.describe() + "): " +
                  what_differs(a, b, kTolerance),
              "resample " + na + " onto the grid of " + nb + ", or connect inputs that share one grid");
}

}  // namespace mf
