// A discrete pairwise MRF (graph, unary costs, pairwise model) and its energy; it knows nothing of images.
#pragma once
#include <array>
#include <limits>
#include <span>
#include <variant>
#include <vector>

namespace mf::nodes::registration {

/// An undirected graph on nodes 0..num_nodes-1. The solvers visit nodes in index order, so number them
/// along memory (a grid's x fastest) for cache-friendly message passing.
struct MrfGraph {
  int num_nodes = 0;
  std::vector<std::array<int, 2>> edges;  ///< (p, q), p != q; a cost table is indexed [label of p][label of q]
  std::vector<int> edge_kind;             ///< per edge, which table of a TablePairwise it uses (0 when empty)
  /// Optional, per node: a block id in [0, num_nodes), for TRW-S to visit blocks in parallel (trws.h);
  /// empty = every node its own block. Any partition gives the sequential result.
  std::vector<int> block;
};

/// The 6-neighbourhood grid: node x + nx (y + ny z); per node its +x, +y, +z edges in that order, each
/// (lower, higher) with edge_kind = axis (0, 1, 2); blocks of 8 x 8 x 8 nodes. Throws mf::Error for a
/// non-positive dimension or more than 1e8 nodes.
MrfGraph grid_graph(int nx, int ny, int nz);

/// General pairwise term: theta_e(a, b) = edge_weight[e] * tables[edge_kind[e]][a][b].
struct TablePairwise {
  std::vector<float> tables;       ///< K tables of L x L, each row-major [a][b]
  std::vector<float> edge_weight;  ///< per edge
};

enum class Norm { squared_l2, l1 };

/// The registration's smoothness on the total displacement: labels are displacement vectors d_l and node p
/// is already displaced by u_p, so theta_e(a, b) = w_e * min(rho((u_p + d_a) - (u_q + d_b)), truncation)
/// with rho = |.|^2 or |.|_1 (any length unit, the same for labels and offsets). Each edge thus has its own
/// L x L table, computed on the fly in the messages rather than stored.
struct DisplacementPairwise {
  std::vector<std::array<float, 3>> labels;       ///< d_l, one per label
  std::vector<std::array<float, 3>> node_offset;  ///< u_p, one per node
  std::vector<float> edge_weight;                 ///< w_e >= 0, per edge
  Norm norm = Norm::squared_l2;
  float truncation = std::numeric_limits<float>::infinity();  ///< in units of rho (mm^2 for squared_l2)
};

using Pairwise = std::variant<TablePairwise, DisplacementPairwise>;

/// E(x) = sum_p unary[p][x_p] + sum_e theta_e(x_p, x_q). Costs must be finite.
struct Mrf {
  MrfGraph graph;
  int num_labels = 0;
  std::vector<float> unary;  ///< [node][label], num_nodes * num_labels, contiguous
  Pairwise pairwise;
};

/// Throws mf::Error naming the first inconsistent field (sizes, edge ends, kinds, non-finite costs,
/// negative displacement weights). The solvers call it first.
void validate(const Mrf& mrf);

/// theta_e(a, b) in double precision; a is the label of edges[e][0], b of edges[e][1].
double pairwise_cost(const Mrf& mrf, int edge, int a, int b);

/// E(labels) on the full graph, in double precision. Throws mf::Error for a wrong size or label.
double energy(const Mrf& mrf, std::span<const int> labels);

enum class MrfStop {
  exact,           ///< tree DP: the exact minimum on its tree
  gap,             ///< TRW-S: (energy - bound) <= relative_gap * |energy|
  stalled,         ///< TRW-S: neither energy nor bound improved for `stall_iterations` iterations
  max_iterations,  ///< TRW-S: ran out of iterations
};

/// A solver's answer: the best labelling found, its full-graph energy and a certified lower bound on min E.
struct MrfSolution {
  std::vector<int> labels;
  double energy = 0.0;
  double lower_bound = -std::numeric_limits<double>::infinity();
  std::vector<double> energy_per_iteration;  ///< TRW-S: the better labelling of each iteration's two passes
  std::vector<double> bound_per_iteration;   ///< TRW-S: the higher bound of each iteration's two passes
                                             ///< (tree DP: one entry each, its energy and bound)
  int iterations = 0;
  MrfStop stop = MrfStop::exact;
};

}  // namespace mf::nodes::registration
