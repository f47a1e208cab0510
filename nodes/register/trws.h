// Sequential tree-reweighted message passing (TRW-S, Kolmogorov 2006) with its lower bound.
#pragma once
#include "nodes/register/mrf.h"

namespace mf::nodes::registration {

struct TrwsOptions {
  int max_iterations = 50;     ///< one iteration = a forward and a backward pass over the nodes
  double relative_gap = 1e-5;  ///< stop when energy - bound <= relative_gap * |energy|
  int stall_iterations = 3;    ///< stop after this many iterations without a lower energy or a bound rise
                               ///< of more than relative_gap * |energy|
};

/// Minimises E over the MRF by TRW-S: messages on every edge in both directions, nodes visited in index
/// order and then back, each node's weight gamma = 1 / max(#lower, #higher neighbours) (its number of
/// monotonic chains). Each pass labels every node given its already-labelled neighbours and the messages
/// of the others, and certifies a lower bound (the sum of the chains' minima); the solution keeps the
/// best labelling and the highest bound. Exact on chains numbered along the chain. The graph's blocks
/// (grid_graph's 8^3) are visited in parallel where no edge joins them, with the same result as the
/// sequential sweep, bit for bit. Throws mf::Error for an invalid MRF or options.
MrfSolution solve_trws(const Mrf& mrf, const TrwsOptions& options = {});

}  // namespace mf::nodes::registration
