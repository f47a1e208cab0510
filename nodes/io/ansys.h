// ANSYS-style text meshes: X.node (node id and coordinates) with X.elem (8 node ids and attributes).
#pragma once
#include <filesystem>
#include <utility>

#include "nodes/types/mesh.h"

namespace mf::nodes::io {

/// The .node and .elem paths of an ANSYS mesh, given either of them.
std::pair<std::filesystem::path, std::filesystem::path> ansys_paths(const std::filesystem::path& path);

/// Reads X.node and X.elem (either path may be given). .node lines are `id x y z` in NWRITE's fixed
/// columns (8 + 3 x 20, where numbers can touch: "0.57E-01-0.40E-02") or separated by blanks; extra
/// values (rotation angles) are ignored. .elem lines are 8 node ids in fixed columns of 6 or 8 (or
/// separated by blanks), then attribute columns. Collapsed hexahedra become VTK wedges and tetrahedra
/// with their orientation kept. Six attribute columns are EWRITE's MAT TYPE REAL SECNUM ESYS IEL and are
/// kept as cell data ansys_mat, ansys_type, ansys_real, ansys_secnum, ansys_esys, ansys_id; another
/// count as ansys_column_9, ansys_column_10, ... Lengths as stored (the shared meshes are in metres).
/// Throws mf::Error with file:line for malformed lines, unknown node ids and unsupported collapses.
Mesh read_ansys(const std::filesystem::path& path);

/// Writes `node_path` (NWRITE columns, %20.13E) and `elem_path` (8 node ids with wedges as I J K K M N
/// O O and tetrahedra as I J K K L L L L, then MAT TYPE REAL SECNUM ESYS IEL from the ansys_* cell data
/// or 1 1 1 1 0 and the 1-based element number). Node ids are 1-based point indices. Triangles and
/// quads cannot be written (mf::Error).
void write_ansys(const Mesh& mesh, const std::filesystem::path& node_path, const std::filesystem::path& elem_path);

}  // namespace mf::nodes::io
