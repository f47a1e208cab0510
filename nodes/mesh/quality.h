// mesh.quality: corner Jacobians, Jacobian ratio and scaled Jacobian per element, the thesis's JR table,
// and the degradation against the atlas mesh (q = JRmin(patient) / JRmin(atlas), epsilon = 1 - mean q).
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct QualityIn {
  std::shared_ptr<const Mesh> mesh, atlas;
};
struct QualityOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Table> jr_table;
  std::shared_ptr<const Scalars> stats;
};
struct QualityParams {};

/// Lower edges of the thesis's Jacobian ratio bins (Tables 6.2-6.6): < 0.03, [0.03, 0.2), [0.2, 0.4),
/// [0.4, 0.6), [0.6, 0.8), [0.8, 1.0]; the first bin also holds inverted elements (JR <= 0).
inline constexpr std::array<double, 6> kJrBinEdges = {-1.0, 0.03, 0.2, 0.4, 0.6, 0.8};
/// The bin of a Jacobian ratio, 0..5.
int jr_bin(double jacobian_ratio);

/// Throws unless `atlas` has the mesh's node count, cell types and connectivity (q needs element e of
/// one to be element e of the other).
void require_same_topology(const Mesh& mesh, const Mesh& atlas);

QualityOut quality_run(const QualityIn& in, const QualityParams& p, const Context& ctx);
NodeType quality_node();

}  // namespace mf::nodes::mesh
