#include "nodes/register/trws.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "framework/context.h"
#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/register/mrf_messages.h"

namespace mf::nodes::registration {
namespace {

// Per node, its edges to lower-numbered neighbours, then those to higher-numbered ones (CSR).
struct Neighbours {
  std::vector<int> start;      // entries of node s: [start[s], start[s + 1])
  std::vector<int> split;      // lower neighbours: [start[s], split[s]); higher: [split[s], start[s + 1])
  std::vector<int> edge;       // per entry
  std::vector<int> side;       // per entry: which endpoint of the edge node s is (0 or 1)
  std::vector<int> neighbour;  // per entry
};

Neighbours neighbours_of(const MrfGraph& g) {
  Neighbours nb;
  const int n = g.num_nodes;
  std::vector<int> lower(n, 0), degree(n, 0);
  for (const auto& [p, q] : g.edges) {
    ++degree[p], ++degree[q];
    ++lower[std::max(p, q)];
  }
  nb.start.assign(n + 1, 0);
  for (int s = 0; s < n; ++s) nb.start[s + 1] = nb.start[s] + degree[s];
  nb.split.resize(n);
  for (int s = 0; s < n; ++s) nb.split[s] = nb.start[s] + lower[s];
  const std::size_t entries = std::size_t(nb.start[n]);
  nb.edge.resize(entries), nb.side.resize(entries), nb.neighbour.resize(entries);
  std::vector<int> next_lower(nb.start.begin(), nb.start.end() - 1), next_higher = nb.split;
  for (int e = 0; e < int(g.edges.size()); ++e)
    for (int k = 0; k < 2; ++k) {
      const int s = g.edges[e][k], t = g.edges[e][1 - k];
      const int j = t < s ? next_lower[s]++ : next_higher[s]++;
      nb.edge[j] = e, nb.side[j] = k, nb.neighbour[j] = t;
    }
  return nb;
}

// The order of a pass, for threads. The graph's blocks (or single nodes) form a DAG: an edge s < t across
// two blocks makes s's block precede t's. Grouped by depth in that DAG (1 + the deepest predecessor), no
// edge joins two blocks of one depth, so a forward pass may visit the depths in increasing order, the
// blocks of one depth in parallel and each block's nodes in index order; a backward pass reverses all
// three. Every node then sees exactly the messages and labels it would in the sequential sweep, so the
// result is the same. A partition whose blocks are not acyclic (not the grid's) falls back to single nodes.
struct Schedule {
  std::vector<int> level_start;  // blocks of depth d: [level_start[d], level_start[d + 1])
  std::vector<int> block_start;  // nodes of block b (in schedule order): node[block_start[b], block_start[b + 1])
  std::vector<int> node;         // in index order within each block
};

bool schedule_blocks(const MrfGraph& g, const std::vector<int>& block, Schedule& out) {
  const int n = g.num_nodes;
  std::vector<int> id(n, -1);  // block labels renumbered 0..B-1
  int B = 0;
  for (int s = 0; s < n; ++s)
    if (id[block[s]] < 0) id[block[s]] = B++;
  std::vector<std::vector<int>> next(B);
  std::vector<int> indegree(B, 0);
  for (const auto& [p, q] : g.edges) {
    const int a = id[block[std::min(p, q)]], b = id[block[std::max(p, q)]];
    if (a != b) next[a].push_back(b), ++indegree[b];
  }
  std::vector<int> depth(B, 0), order;  // Kahn's topological order, longest-path depth
  for (int b = 0; b < B; ++b)
    if (indegree[b] == 0) order.push_back(b);
  for (std::size_t i = 0; i < order.size(); ++i)
    for (int c : next[order[i]]) {
      depth[c] = std::max(depth[c], depth[order[i]] + 1);
      if (--indegree[c] == 0) order.push_back(c);
    }
  if (int(order.size()) != B) return false;  // a cycle
  const int deepest = *std::max_element(depth.begin(), depth.end());
  out.level_start.assign(deepest + 2, 0);
  for (int b = 0; b < B; ++b) ++out.level_start[depth[b] + 1];
  for (int d = 0; d <= deepest; ++d) out.level_start[d + 1] += out.level_start[d];
  std::vector<int> slot(B), fill(out.level_start.begin(), out.level_start.end() - 1);
  for (int b = 0; b < B; ++b) slot[b] = fill[depth[b]]++;
  out.block_start.assign(B + 1, 0);
  for (int s = 0; s < n; ++s) ++out.block_start[slot[id[block[s]]] + 1];
  for (int b = 0; b < B; ++b) out.block_start[b + 1] += out.block_start[b];
  out.node.resize(n);
  std::vector<int> at(out.block_start.begin(), out.block_start.end() - 1);
  for (int s = 0; s < n; ++s) out.node[at[slot[id[block[s]]]]++] = s;
  return true;
}

Schedule schedule_of(const MrfGraph& g) {
  Schedule s;
  if (!g.block.empty() && schedule_blocks(g, g.block, s)) return s;
  std::vector<int> single(g.num_nodes);
  for (int v = 0; v < g.num_nodes; ++v) single[v] = v;
  schedule_blocks(g, single, s);  // edges go from lower to higher nodes: always acyclic
  return s;
}

// One chunk's buffers: the node's cost vectors, each stride() long with +infinity past L, for min_of.
struct Scratch {
  explicit Scratch(int stride) : buffer(4 * std::size_t(stride), std::numeric_limits<float>::infinity()) {
    later = buffer.data(), hat = later + stride, cost = hat + stride, h = cost + stride;
  }
  std::vector<float> buffer;
  float *later, *hat, *cost, *h;
};

class Trws {
 public:
  explicit Trws(const Mrf& mrf)
      : mrf_(mrf), kernel_(mrf), nb_(neighbours_of(mrf.graph)), schedule_(schedule_of(mrf.graph)),
        L_(mrf.num_labels), S_(kernel_.stride()) {
    const int n = mrf.graph.num_nodes;
    messages_.assign(2 * mrf.graph.edges.size() * std::size_t(S_), 0.0f);
    gamma_.resize(n), end_forward_.resize(n), end_backward_.resize(n);
    for (int s = 0; s < n; ++s) {
      const int in = nb_.split[s] - nb_.start[s], out = nb_.start[s + 1] - nb_.split[s];
      const int chains = std::max({in, out, 1});
      gamma_[s] = 1.0f / float(chains);
      // Of the node's chains, (chains - out) end at s in the forward order and (chains - in) backward.
      end_forward_[s] = double(chains - out) / chains;
      end_backward_[s] = double(chains - in) / chains;
    }
    labels_.assign(n, 0);
    constant_.assign(nb_.edge.size(), 0.0);
    end_min_.assign(n, 0.0f);
  }

  const std::vector<int>& labels() const { return labels_; }

  // One pass over the nodes in index order (forward) or back. Updates the messages to later nodes and
  // labels every node; returns the lower bound of the chains after the pass.
  //
  // Why the bound is cheap (our derivation from the paper's decomposition): after the pass, each chain's
  // node term is hat_s / chains_s and its edge terms theta_st - M_st - M_ts. Running the chain's min-sum
  // along the pass order, every edge s -> t contributes exactly the constant c_st removed when M_st was
  // normalised, whatever x_t, so a chain's minimum is the sum of its c's plus min(hat_end / chains_end)
  // at the node where it ends. Summed over all chains: sum_e c_e + sum_s end_s * min hat_s.
  double pass(bool forward) {
    const int n = mrf_.graph.num_nodes, levels = int(schedule_.level_start.size()) - 1;
    for (int k = 0; k < levels; ++k) {
      const int level = forward ? k : levels - 1 - k;
      parallel_for(schedule_.level_start[level], schedule_.level_start[level + 1], 1, [&](std::int64_t lo, std::int64_t hi) {
        Scratch scratch(S_);
        for (std::int64_t b = lo; b < hi; ++b) {
          const int first = schedule_.block_start[b], last = schedule_.block_start[b + 1];
          for (int i = 0; i < last - first; ++i) visit(schedule_.node[forward ? first + i : last - 1 - i], forward, scratch);
        }
      });
    }
    // The bound summed in the sequential sweep's order, so that its bits do not depend on the threads.
    double bound = 0;
    for (int i = 0; i < n; ++i) {
      const int s = forward ? i : n - 1 - i;
      const int later_begin = forward ? nb_.split[s] : nb_.start[s], later_end = forward ? nb_.start[s + 1] : nb_.split[s];
      for (int j = later_begin; j < later_end; ++j) bound += constant_[j];
      const double end = forward ? end_forward_[s] : end_backward_[s];
      if (end > 0) bound += end * end_min_[s];
    }
    return bound;
  }

 private:
  // Node s in a pass: its label given its labelled neighbours, and its messages to the later ones.
  void visit(int s, bool forward, Scratch& x) {
    const int lo = nb_.start[s], mid = nb_.split[s], hi = nb_.start[s + 1];
    const int earlier_begin = forward ? lo : mid, earlier_end = forward ? mid : hi;
    const int later_begin = forward ? mid : lo, later_end = forward ? hi : mid;
    // hat = unary + all incoming messages (the node's reparameterised cost).
    const float* unary = mrf_.unary.data() + std::size_t(s) * L_;
    std::copy(unary, unary + L_, x.later);
    for (int j = later_begin; j < later_end; ++j) add(incoming(j), x.later);
    std::copy(x.later, x.later + L_, x.hat);
    std::copy(x.later, x.later + L_, x.cost);
    for (int j = earlier_begin; j < earlier_end; ++j) {
      add(incoming(j), x.hat);
      kernel_.add_costs(nb_.edge[j], 1 - nb_.side[j], labels_[nb_.neighbour[j]], x.cost);
    }
    labels_[s] = int(std::min_element(x.cost, x.cost + L_) - x.cost);

    const float gamma = gamma_[s];
    for (int j = later_begin; j < later_end; ++j) {
      const float* back = incoming(j);
      for (int a = 0; a < L_; ++a) x.h[a] = gamma * x.hat[a] - back[a];
      float* out = outgoing(j);
      kernel_.send(nb_.edge[j], nb_.side[j], x.h, out);
      const float c = min_of(out, S_);
      for (int b = 0; b < S_; ++b) out[b] -= c;
      constant_[j] = c;
    }
    end_min_[s] = min_of(x.hat, S_);
  }

  // Message into endpoint k of edge e.
  float* message(int e, int k) { return messages_.data() + (2 * std::size_t(e) + k) * S_; }
  float* incoming(int j) { return message(nb_.edge[j], nb_.side[j]); }
  float* outgoing(int j) { return message(nb_.edge[j], 1 - nb_.side[j]); }
  void add(const float* __restrict m, float* __restrict acc) const {
    for (int a = 0; a < L_; ++a) acc[a] += m[a];
  }

  const Mrf& mrf_;
  const MessageKernel kernel_;  // shared by the threads
  Neighbours nb_;
  Schedule schedule_;
  int L_, S_;
  std::vector<float> messages_;  // per edge, the message into endpoint 0 then into endpoint 1, S_ floats each
  std::vector<float> gamma_;
  std::vector<double> end_forward_, end_backward_;
  std::vector<int> labels_;
  std::vector<double> constant_;  // per neighbour entry: the constant its last message was normalised by
  std::vector<float> end_min_;    // per node: min hat after its last visit
};

void validate_options(const TrwsOptions& o) {
  const char* help = "TRW-S needs max_iterations >= 1, relative_gap >= 0 and stall_iterations >= 1";
  if (o.max_iterations < 1)
    throw Error("trws: max_iterations is " + std::to_string(o.max_iterations) + ", below 1", help);
  if (!(o.relative_gap >= 0))
    throw Error("trws: relative_gap is " + std::to_string(o.relative_gap) + ", below 0", help);
  if (o.stall_iterations < 1)
    throw Error("trws: stall_iterations is " + std::to_string(o.stall_iterations) + ", below 1", help);
}

}  // namespace

MrfSolution solve_trws(const Mrf& mrf, const TrwsOptions& options) {
  validate(mrf);
  validate_options(options);
  const std::size_t stride = std::size_t(mrf.num_labels + 7) / 8 * 8;
  require_memory(checked_product({2, mrf.graph.edges.size(), stride, sizeof(float)}),
                 "trws: messages of " + std::to_string(mrf.graph.edges.size()) + " edges x " +
                     std::to_string(mrf.num_labels) + " labels");
  Trws trws(mrf);
  MrfSolution sol;
  sol.energy = std::numeric_limits<double>::infinity();
  int stalled = 0;
  for (int it = 1;; ++it) {
    const double best_energy = sol.energy, best_bound = sol.lower_bound;
    double iteration_energy = std::numeric_limits<double>::infinity();
    double iteration_bound = -std::numeric_limits<double>::infinity();
    for (bool forward : {true, false}) {
      iteration_bound = std::max(iteration_bound, trws.pass(forward));
      const double e = energy(mrf, trws.labels());
      iteration_energy = std::min(iteration_energy, e);
      if (e < sol.energy) sol.energy = e, sol.labels = trws.labels();
    }
    sol.lower_bound = std::max(sol.lower_bound, iteration_bound);
    sol.energy_per_iteration.push_back(iteration_energy);
    sol.bound_per_iteration.push_back(iteration_bound);
    sol.iterations = it;
    const double tolerance = options.relative_gap * std::abs(sol.energy);
    if (sol.energy - sol.lower_bound <= tolerance) {
      sol.stop = MrfStop::gap;
      break;
    }
    const bool improved = it == 1 || sol.energy < best_energy || sol.lower_bound > best_bound + tolerance;
    stalled = improved ? 0 : stalled + 1;
    if (stalled >= options.stall_iterations) {
      sol.stop = MrfStop::stalled;
      break;
    }
    if (it == options.max_iterations) {
      sol.stop = MrfStop::max_iterations;
      break;
    }
  }
  return sol;
}

}  // namespace mf::nodes::registration
