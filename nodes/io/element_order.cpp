#include "nodes/io/element_order.h"

#include <algorithm>
#include <set>

#include "framework/error.h"

namespace mf::nodes::io {

namespace {

// Corner n of the VTK/ANSYS hexahedron sits at (x, y, z) of the unit cube.
constexpr int kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

int corner_at(int x, int y, int z) {
  for (int n = 0; n < 8; ++n)
    if (kCube[n][0] == x && kCube[n][1] == y && kCube[n][2] == z) return n;
  return -1;
}

// The 24 proper rotations of the cube as permutations of its corners: relabelling a hexahedron's
// nodes by one of them keeps its orientation.
const std::vector<std::array<int, 8>>& cube_rotations() {
  static const std::vector<std::array<int, 8>> rotations = [] {
    std::vector<std::array<int, 8>> out;
    int axes[3] = {0, 1, 2};
    do {
      for (int signs = 0; signs < 8; ++signs) {
        // The signed permutation matrix R with R[i][axes[i]] = +-1; keep det(R) = +1.
        int s[3] = {signs & 1 ? -1 : 1, signs & 2 ? -1 : 1, signs & 4 ? -1 : 1};
        int parity = 1;
        for (int i = 0; i < 3; ++i)
          for (int j = i + 1; j < 3; ++j)
            if (axes[i] > axes[j]) parity = -parity;
        if (parity * s[0] * s[1] * s[2] != 1) continue;
        std::array<int, 8> perm{};
        for (int n = 0; n < 8; ++n) {
          int c[3];
          for (int i = 0; i < 3; ++i) {
            int v = kCube[n][axes[i]];
            c[i] = s[i] > 0 ? v : 1 - v;
          }
          perm[n] = corner_at(c[0], c[1], c[2]);
        }
        out.push_back(perm);
      }
    } while (std::next_permutation(axes, axes + 3));
    return out;
  }();
  return rotations;
}

bool distinct(std::initializer_list<std::int64_t> ids) {
  std::set<std::int64_t> s(ids);
  return s.size() == ids.size();
}

}  // namespace

std::vector<std::int64_t> swap_wedge_handedness(const std::vector<std::int64_t>& n) {
  return {n[0], n[2], n[1], n[3], n[5], n[4]};
}

SolidElement from_degenerate_hex(const std::array<std::int64_t, 8>& p) {
  SolidElement out;
  std::set<std::int64_t> unique(p.begin(), p.end());
  if (unique.size() == 8) {
    out.nodes.assign(p.begin(), p.end());
    return out;
  }
  for (const auto& perm : cube_rotations()) {
    std::array<std::int64_t, 8> q;
    for (int n = 0; n < 8; ++n) q[n] = p[perm[n]];
    // Wedge: K = L and O = P. The bottom (I,J,K) is counter-clockwise seen from the top, as in a
    // hexahedron, so VTK's clockwise wedge is (I,K,J, M,O,N).
    if (unique.size() == 6 && q[2] == q[3] && q[6] == q[7] && distinct({q[0], q[1], q[2], q[4], q[5], q[6]})) {
      out.type = CellType::Wedge;
      out.nodes = {q[0], q[2], q[1], q[4], q[6], q[5]};
      return out;
    }
    // Tetrahedron: K = L and M = N = O = P; (I,J,K) counter-clockwise seen from M, as VTK wants.
    if (unique.size() == 4 && q[2] == q[3] && q[4] == q[5] && q[4] == q[6] && q[4] == q[7] &&
        distinct({q[0], q[1], q[2], q[4]})) {
      out.type = CellType::Tetra;
      out.nodes = {q[0], q[1], q[2], q[4]};
      return out;
    }
    if (unique.size() == 5 && q[4] == q[5] && q[4] == q[6] && q[4] == q[7]) {
      out.problem = "is a pyramid (one face collapsed to a point), which morphflow does not support";
      return out;
    }
  }
  out.problem = "repeats node ids in a pattern that is neither a wedge (I J K K M N O O) nor a tetrahedron "
                "(I J K K M M M M)";
  return out;
}

std::array<std::int64_t, 8> to_degenerate_hex(CellType type, const std::int64_t* n) {
  switch (type) {
    case CellType::Hexahedron: return {n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7]};
    case CellType::Wedge: return {n[0], n[2], n[1], n[1], n[3], n[5], n[4], n[4]};
    case CellType::Tetra: return {n[0], n[1], n[2], n[2], n[3], n[3], n[3], n[3]};
    default:
      throw Error(std::string("an ANSYS-style hexahedron cannot hold a ") + cell_type_name(type),
                  "only hexahedra, wedges and tetrahedra can be written to .node/.elem");
  }
}

}  // namespace mf::nodes::io
