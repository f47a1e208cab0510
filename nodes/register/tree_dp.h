// Exact min-sum dynamic programme on a tree (or forest) of an MRF's edges: the `tree` baseline solver.
#pragma once
#include <span>
#include <vector>

#include "nodes/register/mrf.h"

namespace mf::nodes::registration {

/// A minimum spanning forest of `graph` under `edge_cost` (Kruskal, ties broken by the lower edge index);
/// the edge indices in increasing order. Pass the negated edge weights to keep the strongest couplings.
/// Throws mf::Error when edge_cost has the wrong size.
std::vector<int> spanning_tree(const MrfGraph& graph, std::span<const float> edge_cost);

/// Minimises E restricted to the edges `tree_edges` exactly (leaves-to-root messages, then back-tracking).
/// The solution's energy is that labelling's energy on the full graph; its bound is the tree minimum plus
/// each dropped edge's smallest cost, which no labelling of the full graph can undercut. Throws mf::Error
/// for an invalid MRF or when tree_edges repeats an edge, leaves the graph or closes a cycle.
MrfSolution solve_tree(const Mrf& mrf, std::span<const int> tree_edges);

}  // namespace mf::nodes::registration
