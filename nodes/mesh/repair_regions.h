// The mesh repair's local regions: node-element adjacency, connected groups of bad elements, rings of
// neighbour nodes, how a surface node may move, and the region problem handed to the optimiser.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "nodes/mesh/repair_energy.h"
#include "nodes/types/mesh.h"

namespace mf::nodes::mesh {

/// The volume elements around every node (compressed rows).
struct NodeCells {
  std::vector<std::int64_t> offsets, cells;  ///< node n's cells are cells[offsets[n] .. offsets[n+1])
  explicit NodeCells(const Mesh& mesh);
  std::span<const std::int64_t> of(std::int64_t node) const {
    return {cells.data() + offsets[node], cells.data() + offsets[node + 1]};
  }
};

/// Connected components of `bad` (element ids) through shared nodes; each in increasing element order,
/// ordered by their first element.
std::vector<std::vector<std::int64_t>> connected_elements(const Mesh& mesh, const NodeCells& around,
                                                          std::vector<std::int64_t> bad);

/// How a node may move: a 3x3 row-major projector of its steps (identity: free; zero: fixed).
using Projector = std::array<double, 9>;
inline constexpr Projector kFree = {1, 0, 0, 0, 1, 0, 0, 0, 1};
inline constexpr Projector kFixed = {};
/// The motions of a boundary node that keep it on the mesh's boundary surface, to first order: from the
/// unit normals n_f of the boundary faces around it, C = sum n_f n_f^T; the eigenvectors of C whose
/// eigenvalue is under a fifth of the largest span the allowed steps (a smooth patch: its tangent plane;
/// a crease, where normals differ by more than about 25 degrees: the crease line; a corner: none).
/// A node on no boundary face gets kFixed.
Projector surface_projector(const Mesh& mesh, const NodeCells& around, std::int64_t node);

/// The nodes of the elements around `nodes` that are not in `nodes`, sorted (one ring of neighbours).
std::vector<std::int64_t> neighbour_ring(const Mesh& mesh, const NodeCells& around,
                                         const std::vector<std::int64_t>& nodes);

/// The optimiser's view of the region whose movable nodes are `movable` (global ids, each with
/// its projector): every volume element around them, with their other nodes fixed. `cells` receives the
/// global ids of those elements, `local` the global id of each local node.
RegionProblem region_problem(const Mesh& mesh, const NodeCells& around, const std::vector<std::int64_t>& movable,
                             const std::vector<Projector>& projectors, std::vector<std::int64_t>& cells,
                             std::vector<std::int64_t>& local);

}  // namespace mf::nodes::mesh
