#include "nodes/register/tree_dp.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "framework/error.h"
#include "nodes/register/mrf_messages.h"

namespace mf::nodes::registration {
namespace {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  // Joins the sets of a and b; false when they were one set already (the edge would close a cycle).
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  int find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  std::vector<int> parent_;
};

// The forest rooted at each component's lowest node: nodes in breadth-first order (parents first), and per
// node the edge to its parent (-1 at a root) with the node's endpoint index on it.
struct RootedForest {
  std::vector<int> order, parent_edge, side;
};

RootedForest root_forest(const MrfGraph& g, std::span<const int> tree_edges) {
  const int n = g.num_nodes;
  std::vector<int> start(n + 1, 0), entry(2 * tree_edges.size());
  for (int e : tree_edges) ++start[g.edges[e][0] + 1], ++start[g.edges[e][1] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> next(start.begin(), start.end() - 1);
  for (int e : tree_edges) entry[next[g.edges[e][0]]++] = e, entry[next[g.edges[e][1]]++] = e;
  RootedForest f;
  f.order.reserve(n);
  f.parent_edge.assign(n, -1), f.side.assign(n, 0);
  std::vector<char> seen(n, 0);
  for (int root = 0; root < n; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    f.order.push_back(root);
    for (std::size_t i = f.order.size() - 1; i < f.order.size(); ++i) {
      const int v = f.order[i];
      for (int j = start[v]; j < start[v + 1]; ++j) {
        const int e = entry[j], k = g.edges[e][0] == v ? 1 : 0, child = g.edges[e][k];
        if (seen[child]) continue;
        seen[child] = 1;
        f.parent_edge[child] = e, f.side[child] = k;
        f.order.push_back(child);
      }
    }
  }
  return f;
}

void check_forest(const MrfGraph& g, std::span<const int> tree_edges) {
  const char* help = "give each edge of a tree or forest of the graph once, e.g. from spanning_tree";
  std::vector<char> used(g.edges.size(), 0);
  UnionFind sets(g.num_nodes);
  for (int e : tree_edges) {
    if (e < 0 || std::size_t(e) >= g.edges.size())
      throw Error("tree dp: tree edge " + std::to_string(e) + " is not one of the graph's " +
                      std::to_string(g.edges.size()) + " edges",
                  help);
    if (used[e]) throw Error("tree dp: tree edge " + std::to_string(e) + " is given twice", help);
    used[e] = 1;
    if (!sets.unite(g.edges[e][0], g.edges[e][1]))
      throw Error("tree dp: tree edge " + std::to_string(e) + " closes a cycle", help);
  }
}

}  // namespace

std::vector<int> spanning_tree(const MrfGraph& graph, std::span<const float> edge_cost) {
  if (edge_cost.size() != graph.edges.size())
    throw Error("tree dp: edge_cost has " + std::to_string(edge_cost.size()) + " values for " +
                    std::to_string(graph.edges.size()) + " edges",
                "give one cost per edge");
  for (float c : edge_cost)
    if (!std::isfinite(c)) throw Error("tree dp: edge_cost holds a non-finite cost", "give finite edge costs");
  std::vector<int> order(graph.edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return edge_cost[a] < edge_cost[b]; });
  UnionFind sets(graph.num_nodes);
  std::vector<int> tree;
  for (int e : order)
    if (sets.unite(graph.edges[e][0], graph.edges[e][1])) tree.push_back(e);
  std::sort(tree.begin(), tree.end());
  return tree;
}

MrfSolution solve_tree(const Mrf& mrf, std::span<const int> tree_edges) {
  validate(mrf);
  const MrfGraph& g = mrf.graph;
  check_forest(g, tree_edges);
  MessageKernel kernel(mrf);
  const int n = g.num_nodes, L = mrf.num_labels, S = kernel.stride();
  const RootedForest f = root_forest(g, tree_edges);

  // Leaves to roots: belief[v] = unary[v] + the messages of v's children; each message is normalised and
  // its minimum added to the tree's minimum, so the floats stay small.
  std::vector<float> belief(std::size_t(n) * S, 0.0f), message(S);
  for (int v = 0; v < n; ++v)
    std::copy_n(mrf.unary.data() + std::size_t(v) * L, L, belief.data() + std::size_t(v) * S);
  double tree_minimum = 0;
  for (auto it = f.order.rbegin(); it != f.order.rend(); ++it) {
    const int v = *it, e = f.parent_edge[v];
    const float* bv = belief.data() + std::size_t(v) * S;
    if (e < 0) {
      tree_minimum += *std::min_element(bv, bv + L);
      continue;
    }
    kernel.send(e, f.side[v], bv, message.data());
    const float c = *std::min_element(message.begin(), message.begin() + L);
    tree_minimum += c;
    float* bp = belief.data() + std::size_t(g.edges[e][1 - f.side[v]]) * S;
    for (int b = 0; b < L; ++b) bp[b] += message[b] - c;
  }

  // Roots to leaves: each node's best label given its parent's.
  MrfSolution sol;
  sol.labels.assign(n, 0);
  std::vector<float> cost(S);
  for (int v : f.order) {
    const int e = f.parent_edge[v];
    std::copy_n(belief.data() + std::size_t(v) * S, L, cost.data());
    if (e >= 0) kernel.add_costs(e, 1 - f.side[v], sol.labels[g.edges[e][1 - f.side[v]]], cost.data());
    sol.labels[v] = int(std::min_element(cost.begin(), cost.begin() + L) - cost.begin());
  }

  // E(x) = E_tree(x) + sum of the dropped edges' costs >= tree minimum + sum of their minima.
  std::vector<char> in_tree(g.edges.size(), 0);
  for (int e : tree_edges) in_tree[e] = 1;
  const std::vector<float> zero(S, 0.0f);
  double bound = tree_minimum;
  for (int e = 0; e < int(g.edges.size()); ++e) {
    if (in_tree[e]) continue;
    kernel.send(e, 0, zero.data(), message.data());
    bound += *std::min_element(message.begin(), message.begin() + L);
  }
  sol.energy = energy(mrf, sol.labels);
  sol.lower_bound = bound;
  sol.energy_per_iteration = {sol.energy};
  sol.bound_per_iteration = {bound};
  sol.iterations = 1;
  sol.stop = MrfStop::exact;
  return sol;
}

}  // namespace mf::nodes::registration
