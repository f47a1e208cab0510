#include "nodes/register/mrf.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "framework/error.h"
#include "nodes/register/mrf_messages.h"
#include "nodes/register/tree_dp.h"
#include "nodes/register/trws.h"

using namespace mf;
using namespace mf::nodes::registration;

namespace {

// A uniform float in [lo, hi) from the 24 top bits, the same on every standard library.
struct Rng {
  explicit Rng(unsigned seed) : engine(seed) {}
  float uniform(float lo, float hi) { return lo + (hi - lo) * float(engine() >> 8) * (1.0f / 16777216.0f); }
  int below(int n) { return int(engine() % unsigned(n)); }
  std::mt19937 engine;
};

MrfGraph chain_graph(int n) {
  MrfGraph g;
  g.num_nodes = n;
  for (int i = 0; i + 1 < n; ++i) g.edges.push_back({i, i + 1});
  return g;
}

// A random tree whose node numbers are shuffled and whose edges point either way, so that TRW-S meets
// nodes with several lower or higher neighbours and the tables are read in both orientations.
MrfGraph random_tree(int n, Rng& rng) {
  std::vector<int> name(n);
  std::iota(name.begin(), name.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(name[i], name[rng.below(i + 1)]);
  MrfGraph g;
  g.num_nodes = n;
  for (int i = 1; i < n; ++i) {
    const int p = name[rng.below(i)], q = name[i];
    g.edges.push_back(rng.below(2) ? std::array{p, q} : std::array{q, p});
  }
  return g;
}

// Random unary in [0, 1), one random table per edge kind (one per edge when the graph has no kinds), and
// per-edge weights in [0.5, 1.5) times `strength`.
Mrf random_table_mrf(MrfGraph g, int labels, Rng& rng, float strength = 1.0f) {
  Mrf m;
  m.num_labels = labels;
  const int kinds = g.edge_kind.empty() ? int(g.edges.size()) : 3;
  if (g.edge_kind.empty()) {
    g.edge_kind.resize(g.edges.size());
    std::iota(g.edge_kind.begin(), g.edge_kind.end(), 0);
  }
  m.unary.resize(std::size_t(g.num_nodes) * labels);
  for (float& u : m.unary) u = rng.uniform(0, 1);
  TablePairwise t;
  t.tables.resize(std::size_t(std::max(kinds, 1)) * labels * labels);
  for (float& v : t.tables) v = rng.uniform(0, 1);
  for (std::size_t e = 0; e < g.edges.size(); ++e) t.edge_weight.push_back(strength * rng.uniform(0.5f, 1.5f));
  m.graph = std::move(g);
  m.pairwise = std::move(t);
  return m;
}

// Labels: zero plus `steps` steps of `step` along +-x, +-y, +-z (the registration's label set).
std::vector<std::array<float, 3>> axis_labels(int steps, float step) {
  std::vector<std::array<float, 3>> d{{0, 0, 0}};
  for (int axis = 0; axis < 3; ++axis)
    for (int s = 1; s <= steps; ++s)
      for (float sign : {1.0f, -1.0f}) {
        std::array<float, 3> v{0, 0, 0};
        v[axis] = sign * step * float(s);
        d.push_back(v);
      }
  return d;
}

Mrf random_displacement_mrf(MrfGraph g, std::vector<std::array<float, 3>> labels, Norm norm, float truncation,
                            Rng& rng) {
  Mrf m;
  m.num_labels = int(labels.size());
  m.unary.resize(std::size_t(g.num_nodes) * m.num_labels);
  for (float& u : m.unary) u = rng.uniform(0, 4);
  DisplacementPairwise d;
  d.labels = std::move(labels);
  for (int p = 0; p < g.num_nodes; ++p)
    d.node_offset.push_back({rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)});
  for (std::size_t e = 0; e < g.edges.size(); ++e) d.edge_weight.push_back(rng.uniform(0.1f, 1.0f));
  d.norm = norm;
  d.truncation = truncation;
  m.graph = std::move(g);
  m.pairwise = std::move(d);
  return m;
}

// The same MRF with the displacement pairwise term written out as one table per edge.
Mrf as_tables(const Mrf& m) {
  Mrf t = m;
  const auto& d = std::get<DisplacementPairwise>(m.pairwise);
  const int L = m.num_labels;
  t.graph.edge_kind.resize(m.graph.edges.size());
  std::iota(t.graph.edge_kind.begin(), t.graph.edge_kind.end(), 0);
  TablePairwise tp;
  tp.edge_weight = d.edge_weight;
  for (std::size_t e = 0; e < m.graph.edges.size(); ++e)
    for (int a = 0; a < L; ++a)
      for (int b = 0; b < L; ++b)
        tp.tables.push_back(d.edge_weight[e] > 0 ? float(pairwise_cost(m, int(e), a, b) / d.edge_weight[e]) : 0.0f);
  t.pairwise = std::move(tp);
  return t;
}

double brute_force_minimum(const Mrf& m) {
  std::vector<int> x(m.graph.num_nodes, 0);
  double best = std::numeric_limits<double>::infinity();
  while (true) {
    best = std::min(best, energy(m, x));
    int p = 0;
    while (p < m.graph.num_nodes && ++x[p] == m.num_labels) x[p++] = 0;
    if (p == m.graph.num_nodes) return best;
  }
}

// Absolute slack for comparing float-derived bounds and energies with double ones.
double slack(double e) { return 1e-4 * (1 + std::abs(e)); }

}  // namespace

TEST_CASE("grid_graph numbers nodes x fastest and links each node to its +x, +y and +z neighbours", "[mrf]") {
  const MrfGraph g = grid_graph(3, 2, 2);
  CHECK(g.num_nodes == 12);
  REQUIRE(g.edges.size() == 2 * 2 * 2 + 3 * 1 * 2 + 3 * 2 * 1);
  CHECK(g.edges[0] == std::array{0, 1});
  CHECK(g.edges[1] == std::array{0, 3});
  CHECK(g.edges[2] == std::array{0, 6});
  CHECK(g.edge_kind[0] == 0);
  CHECK(g.edge_kind[1] == 1);
  CHECK(g.edge_kind[2] == 2);
  for (const auto& [p, q] : g.edges) CHECK(p < q);
  CHECK_THROWS_WITH(grid_graph(0, 2, 2), "mrf: grid 0 x 2 x 2 has a dimension below 1 or more than 1e8 nodes");
}

TEST_CASE("energy adds the unary costs and the weighted pairwise costs of a labelling", "[mrf]") {
  Mrf m;
  m.graph = chain_graph(2);
  m.num_labels = 2;
  m.unary = {1, 2, 10, 20};
  m.pairwise = TablePairwise{{0, 3, 5, 0}, {2}};
  CHECK(energy(m, std::vector{0, 0}) == 11);
  CHECK(energy(m, std::vector{0, 1}) == 1 + 20 + 2 * 3);
  CHECK(energy(m, std::vector{1, 0}) == 2 + 10 + 2 * 5);

  DisplacementPairwise d;
  d.labels = {{0, 0, 0}, {1, 0, 0}};
  d.node_offset = {{0, 0, 0}, {0, 2, 0}};
  d.edge_weight = {0.5f};
  m.pairwise = d;
  // total displacements (1, 0, 0) and (0, 2, 0): |(1, -2, 0)|^2 = 5
  CHECK(energy(m, std::vector{1, 0}) == Approx(2 + 10 + 0.5 * 5));
  d.norm = Norm::l1;
  d.truncation = 2.5f;
  m.pairwise = d;
  CHECK(energy(m, std::vector{1, 0}) == Approx(2 + 10 + 0.5 * 2.5));  // |.|_1 = 3, truncated to 2.5
}

TEST_CASE("tree dp equals the brute-force minimum on random chains and trees", "[mrf]") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const int n = 4 + int(seed % 4), labels = 3 + int(seed % 2);
    const Mrf m = random_table_mrf(seed % 3 == 0 ? chain_graph(n) : random_tree(n, rng), labels, rng, 2.0f);
    std::vector<int> all(m.graph.edges.size());
    std::iota(all.begin(), all.end(), 0);
    const MrfSolution s = solve_tree(m, all);
    const double best = brute_force_minimum(m);
    INFO("seed " << seed);
    CHECK(s.energy == Approx(best).margin(1e-9));
    CHECK(s.energy == energy(m, s.labels));
    CHECK(s.lower_bound == Approx(best).margin(slack(best)));
    CHECK(s.stop == MrfStop::exact);
  }
}

TEST_CASE("trws is exact after one iteration on a chain numbered along the chain", "[mrf]") {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const Mrf m = random_table_mrf(chain_graph(8), 4, rng, 2.0f);
    TrwsOptions o;
    o.max_iterations = 1;
    const MrfSolution s = solve_trws(m, o);
    const double best = brute_force_minimum(m);
    INFO("seed " << seed);
    CHECK(s.energy == Approx(best).margin(1e-9));
    CHECK(s.lower_bound == Approx(best).margin(slack(best)));
  }
}

TEST_CASE("trws finds the minimum and a tight bound on random trees in any node order", "[mrf]") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const Mrf m = random_table_mrf(random_tree(7, rng), 3, rng, 2.0f);
    TrwsOptions o;
    o.max_iterations = 200;
    o.relative_gap = 1e-6;
    const MrfSolution s = solve_trws(m, o);
    const double best = brute_force_minimum(m);
    INFO("seed " << seed << ", " << s.iterations << " iterations");
    CHECK(s.energy == Approx(best).margin(1e-9));
    CHECK(s.lower_bound == Approx(best).margin(slack(best)));
  }
}

TEST_CASE("trws reaches the minimum of binary submodular grids with a tight bound", "[mrf]") {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    Mrf m = random_table_mrf(seed % 2 ? grid_graph(2, 2, 2) : grid_graph(3, 2, 2), 2, rng, 1.5f);
    // theta(0,0) + theta(1,1) <= theta(0,1) + theta(1,0): raise the disagreeing entries where needed.
    auto& t = std::get<TablePairwise>(m.pairwise).tables;
    for (std::size_t k = 0; k < t.size(); k += 4) {
      const float excess = t[k] + t[k + 3] - t[k + 1] - t[k + 2];
      if (excess > 0) t[k + 1] += excess + 0.1f;
    }
    TrwsOptions o;
    o.max_iterations = 500;
    o.relative_gap = 1e-7;
    const MrfSolution s = solve_trws(m, o);
    const double best = brute_force_minimum(m);
    INFO("seed " << seed << ", " << s.iterations << " iterations, bound " << s.lower_bound);
    CHECK(s.energy == Approx(best).margin(1e-9));
    CHECK(s.lower_bound == Approx(best).margin(slack(best)));
  }
}

TEST_CASE("on loopy random grids every trws bound is below the minimum, which trws mostly finds", "[mrf]") {
  int exact = 0, runs = 0;
  for (int shape = 0; shape < 2; ++shape)
    for (unsigned seed = 1; seed <= 30; ++seed) {
      Rng rng(100 * shape + seed);
      const Mrf m = shape == 0 ? random_table_mrf(grid_graph(2, 2, 2), 3, rng, 4.0f)
                               : random_table_mrf(grid_graph(3, 2, 1), 4, rng, 4.0f);
      TrwsOptions o;
      o.max_iterations = 100;
      const MrfSolution s = solve_trws(m, o);
      const double best = brute_force_minimum(m);
      INFO("shape " << shape << ", seed " << seed);
      for (double b : s.bound_per_iteration) CHECK(b <= best + slack(best));
      CHECK(s.energy >= best - 1e-9);
      CHECK(s.energy == Approx(energy(m, s.labels)).margin(0));
      for (std::size_t i = 1; i < s.bound_per_iteration.size(); ++i)  // TRW-S never lowers its bound
        CHECK(s.bound_per_iteration[i] >= s.bound_per_iteration[i - 1] - slack(best));
      ++runs;
      exact += std::abs(s.energy - best) < 1e-9;
    }
  std::printf("trws found the brute-force minimum in %d of %d loopy grids\n", exact, runs);
  CHECK(exact >= runs * 8 / 10);
}

TEST_CASE("the trws bound is below the energy of every single-node change of its labelling", "[mrf]") {
  Rng rng(5);
  const Mrf m = random_table_mrf(grid_graph(5, 4, 3), 5, rng, 1.0f);
  const MrfSolution s = solve_trws(m, {});
  CHECK(s.lower_bound <= s.energy + slack(s.energy));
  std::vector<int> x = s.labels;
  for (int p = 0; p < m.graph.num_nodes; ++p)
    for (int l = 0; l < m.num_labels; ++l) {
      const int keep = x[p];
      x[p] = l;
      CHECK(s.lower_bound <= energy(m, x) + slack(s.energy));
      x[p] = keep;
    }
}

TEST_CASE("the displacement path sends the same messages as its costs written out as tables", "[mrf]") {
  const auto labels = axis_labels(2, 0.7f);
  const float inf = std::numeric_limits<float>::infinity();
  int case_index = 0;
  for (const auto& [norm, truncation] : {std::pair{Norm::squared_l2, inf}, std::pair{Norm::squared_l2, 3.0f},
                                         std::pair{Norm::l1, inf}, std::pair{Norm::l1, 1.5f}}) {
    Rng rng(40 + case_index++);
    const Mrf fast = random_displacement_mrf(grid_graph(3, 2, 2), labels, norm, truncation, rng);
    const Mrf slow = as_tables(fast);
    validate(slow);
    MessageKernel kf(fast), ks(slow);
    const int L = fast.num_labels;
    std::vector<float> h(kf.stride()), mf_(kf.stride()), ms(ks.stride()), af(L), as(L);
    for (int e = 0; e < int(fast.graph.edges.size()); ++e)
      for (int from = 0; from < 2; ++from) {
        for (int a = 0; a < L; ++a) h[a] = rng.uniform(0, 3);
        kf.send(e, from, h.data(), mf_.data());
        ks.send(e, from, h.data(), ms.data());
        for (int b = 0; b < L; ++b) REQUIRE(mf_[b] == Approx(ms[b]).margin(1e-4));
        const int a = rng.below(L);
        std::fill(af.begin(), af.end(), 0.0f), std::fill(as.begin(), as.end(), 0.0f);
        kf.add_costs(e, from, a, af.data());
        ks.add_costs(e, from, a, as.data());
        for (int b = 0; b < L; ++b) REQUIRE(af[b] == Approx(as[b]).margin(1e-4));
      }
    const MrfSolution sf = solve_trws(fast, {}), ss = solve_trws(slow, {});
    INFO("norm " << int(norm) << ", truncation " << truncation);
    CHECK(sf.labels == ss.labels);
    CHECK(sf.energy == Approx(ss.energy).margin(1e-4));
    CHECK(sf.lower_bound == Approx(ss.lower_bound).margin(1e-3));
    REQUIRE(sf.energy_per_iteration.size() == ss.energy_per_iteration.size());
    for (std::size_t i = 0; i < sf.energy_per_iteration.size(); ++i)
      CHECK(sf.energy_per_iteration[i] == Approx(ss.energy_per_iteration[i]).margin(1e-4));
  }
}

TEST_CASE("the tree solver on a grid reports the full grid energy and a bound below the minimum", "[mrf]") {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const Mrf m = random_table_mrf(grid_graph(2, 2, 2), 3, rng, 1.0f);
    std::vector<float> cost;
    for (float w : std::get<TablePairwise>(m.pairwise).edge_weight) cost.push_back(-w);
    const std::vector<int> tree = spanning_tree(m.graph, cost);
    REQUIRE(tree.size() == 7);
    const MrfSolution s = solve_tree(m, tree);
    const double best = brute_force_minimum(m);
    CHECK(s.energy == energy(m, s.labels));
    CHECK(s.lower_bound <= best + slack(best));
    CHECK(s.energy >= best - 1e-9);
  }
}

TEST_CASE("spanning_tree keeps the cheapest edges that close no cycle", "[mrf]") {
  MrfGraph g;
  g.num_nodes = 4;
  g.edges = {{0, 1}, {1, 2}, {0, 2}, {2, 3}, {1, 3}};
  CHECK(spanning_tree(g, std::vector<float>{5, 1, 2, 9, 3}) == std::vector<int>{1, 2, 4});
  CHECK(spanning_tree(g, std::vector<float>{1, 1, 1, 1, 1}) == std::vector<int>{0, 1, 3});  // ties: lower index
}

TEST_CASE("trws on a graph without edges labels each node with its cheapest unary cost", "[mrf]") {
  Mrf m;
  m.graph.num_nodes = 3;
  m.num_labels = 3;
  m.unary = {3, 1, 2, 0, 5, 5, 7, 7, 6};
  m.pairwise = TablePairwise{};
  const MrfSolution s = solve_trws(m, {});
  CHECK(s.labels == std::vector{1, 0, 2});
  CHECK(s.energy == 7);
  CHECK(s.lower_bound == 7);
  CHECK(s.stop == MrfStop::gap);
  CHECK(s.iterations == 1);
}

TEST_CASE("trws on a 20x20x15 grid with 31 displacement labels ends with a small gap", "[mrf]") {
  const int nx = 20, ny = 20, nz = 15;
  Mrf m;
  m.graph = grid_graph(nx, ny, nz);
  DisplacementPairwise d;
  d.labels = axis_labels(5, 1.0f);
  m.num_labels = int(d.labels.size());
  // A registration-like cost: each node prefers the label nearest a smooth target displacement, plus noise,
  // and the current offsets are a smooth field.
  Rng rng(11);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const float t[3] = {3 * std::sin(0.3f * x), 2 * std::cos(0.2f * y), 1.5f * std::sin(0.25f * (y + z))};
        for (const auto& l : d.labels)
          m.unary.push_back(std::abs(l[0] - t[0]) + std::abs(l[1] - t[1]) + std::abs(l[2] - t[2]) +
                            rng.uniform(0, 2));
        d.node_offset.push_back({0.5f * std::sin(0.1f * z), 0.0f, 0.3f * std::cos(0.1f * x)});
      }
  d.edge_weight.assign(m.graph.edges.size(), 0.2f);
  m.pairwise = d;
  TrwsOptions o;
  o.max_iterations = 20;
  const MrfSolution s = solve_trws(m, o);
  const double zero = energy(m, std::vector<int>(m.graph.num_nodes, 0));
  const double gap = (s.energy - s.lower_bound) / std::abs(s.energy);
  std::printf("trws 20x20x15x31: %d iterations, energy %.6g (all-zero labelling %.6g), bound %.6g, gap %.3g%%\n",
              s.iterations, s.energy, zero, s.lower_bound, 100 * gap);
  CHECK(s.energy < zero);
  CHECK(s.lower_bound <= s.energy + slack(s.energy));
  CHECK(gap < 0.01);
}

TEST_CASE("trws gives the sequential sweep's result, bit for bit, whatever blocks it visits in parallel", "[mrf]") {
  // One block holding every node is the sequential sweep itself; grid_graph's 8^3 blocks, single nodes
  // (no blocks) and a random partition (cyclic between blocks: refused, single nodes instead) must agree.
  const int nx = 19, ny = 17, nz = 11;
  Mrf m;
  m.graph = grid_graph(nx, ny, nz);
  DisplacementPairwise d;
  d.labels = axis_labels(5, 1.0f);
  m.num_labels = int(d.labels.size());
  Rng rng(12);
  for (int v = 0; v < m.graph.num_nodes; ++v) {
    for (std::size_t l = 0; l < d.labels.size(); ++l) m.unary.push_back(rng.uniform(0, 4));
    d.node_offset.push_back({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
  }
  d.edge_weight.assign(m.graph.edges.size(), 0.3f);
  m.pairwise = d;
  TrwsOptions o;
  o.max_iterations = 4;
  o.stall_iterations = 10;
  Mrf sequential = m;
  sequential.graph.block.assign(std::size_t(m.graph.num_nodes), 0);
  const MrfSolution reference = solve_trws(sequential, o);
  Mrf single = m, random_blocks = m;
  single.graph.block.clear();
  for (auto& b : random_blocks.graph.block) b = int(rng.uniform(0, 50));
  for (const Mrf* variant : {&m, &single, &random_blocks}) {
    const MrfSolution s = solve_trws(*variant, o);
    CHECK(s.labels == reference.labels);
    CHECK(s.energy == reference.energy);
    CHECK(s.bound_per_iteration == reference.bound_per_iteration);
    CHECK(s.energy_per_iteration == reference.energy_per_iteration);
  }
}

TEST_CASE("an inconsistent mrf is refused with the field that is wrong", "[mrf]") {
  Mrf m;
  m.graph = chain_graph(2);
  m.num_labels = 3;
  m.unary = {1, 2, 3, 4, 5};
  m.pairwise = TablePairwise{std::vector<float>(9, 0.0f), {1}};
  try {
    solve_trws(m, {});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "mrf: unary has 5 values, expected 2 nodes x 3 labels");
  }
  m.unary.push_back(6);
  m.graph.edges.push_back({1, 1});
  CHECK_THROWS_WITH(validate(m), "mrf: edge 1 (1, 1) is a loop or leaves the 2 nodes");
  m.graph.edges.pop_back();
  CHECK_NOTHROW(validate(m));
  CHECK_THROWS_WITH(energy(m, std::vector{0, 3}), "mrf: node 1 has label 3, outside [0, 3)");
  TrwsOptions o;
  o.max_iterations = 0;
  CHECK_THROWS_WITH(solve_trws(m, o), "trws: max_iterations is 0, below 1");

  DisplacementPairwise d;
  d.labels = {{0, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
  d.node_offset = {{0, 0, 0}, {0, 0, 0}};
  d.edge_weight = {-1};
  m.pairwise = d;
  CHECK_THROWS_WITH(validate(m), "mrf: edge_weight holds -1, below 0 or not finite");
}

TEST_CASE("tree dp refuses tree edges that repeat or close a cycle", "[mrf]") {
  Rng rng(3);
  const Mrf m = random_table_mrf(grid_graph(2, 2, 1), 2, rng);
  CHECK_THROWS_WITH(solve_tree(m, std::vector{0, 0}), "tree dp: tree edge 0 is given twice");
  CHECK_THROWS_WITH(solve_tree(m, std::vector{0, 1, 2, 3}), "tree dp: tree edge 3 closes a cycle");
  CHECK_THROWS_WITH(solve_tree(m, std::vector{7}), "tree dp: tree edge 7 is not one of the graph's 4 edges");
}
