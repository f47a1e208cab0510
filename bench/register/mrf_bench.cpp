// MRF solver benchmark: TRW-S and tree DP on registration-sized control grids with 31 displacement labels.
// Usage: bench_mrf [ITERATIONS]; prints Markdown rows for bench/RESULTS.md (best of 3 runs each).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <ctime>

#include "nodes/register/mrf.h"
#include "nodes/register/tree_dp.h"
#include "nodes/register/trws.h"

using namespace mf::nodes::registration;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds of this thread: on a shared VM the wall time also counts other processes' turns.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Zero plus 5 steps along +-x, +-y, +-z (31 labels); unary = L1 distance to a smooth target plus noise;
// offsets u_p a smooth field; one smoothness weight. The same problem as the 20x20x15 test.
Mrf registration_like(int nx, int ny, int nz, Norm norm) {
  Mrf m;
  m.graph = grid_graph(nx, ny, nz);
  DisplacementPairwise d;
  d.labels.push_back({0, 0, 0});
  for (int axis = 0; axis < 3; ++axis)
    for (int s = 1; s <= 5; ++s)
      for (float sign : {1.0f, -1.0f}) {
        std::array<float, 3> v{0, 0, 0};
        v[axis] = sign * float(s);
        d.labels.push_back(v);
      }
  m.num_labels = int(d.labels.size());
  std::mt19937 rng(11);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const float t[3] = {3 * std::sin(0.3f * x), 2 * std::cos(0.2f * y), 1.5f * std::sin(0.25f * (y + z))};
        for (const auto& l : d.labels)
          m.unary.push_back(std::abs(l[0] - t[0]) + std::abs(l[1] - t[1]) + std::abs(l[2] - t[2]) +
                            2.0f * float(rng() >> 8) / 16777216.0f);
        d.node_offset.push_back({0.5f * std::sin(0.1f * z), 0.0f, 0.3f * std::cos(0.1f * x)});
      }
  d.edge_weight.assign(m.graph.edges.size(), 0.2f);
  d.norm = norm;
  m.pairwise = d;
  return m;
}

// The same costs as one L x L table per grid axis: exact when every node has the same offset, so the
// offsets are zeroed first; this times the general path on the same shape.
Mrf as_axis_tables(Mrf m) {
  auto& d = std::get<DisplacementPairwise>(m.pairwise);
  for (auto& u : d.node_offset) u = {0, 0, 0};
  TablePairwise t;
  const int L = m.num_labels;
  t.tables.resize(3 * std::size_t(L) * L);
  for (int axis = 0; axis < 3; ++axis)
    for (int a = 0; a < L; ++a)
      for (int b = 0; b < L; ++b) {
        float s = 0;
        for (int k = 0; k < 3; ++k) s += (d.labels[a][k] - d.labels[b][k]) * (d.labels[a][k] - d.labels[b][k]);
        t.tables[(std::size_t(axis) * L + a) * L + b] = s;
      }
  t.edge_weight = d.edge_weight;
  m.pairwise = std::move(t);
  return m;
}

void run(const std::string& name, const Mrf& m, int iterations) {
  TrwsOptions o;
  o.max_iterations = iterations;
  o.relative_gap = 0;
  o.stall_iterations = iterations + 1;
  double best = 1e30, best_cpu = 1e30;
  MrfSolution s;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    s = solve_trws(m, o);
    best = std::min(best, seconds_since(t0));
    best_cpu = std::min(best_cpu, cpu_seconds() - c0);
  }
  std::printf("| %s | TRW-S, %d iterations | %.3f s | %.3f s | %.1f ms | %.6g | %.6g | %.3g%% |\n", name.c_str(),
              s.iterations, best, best_cpu, 1e3 * best_cpu / s.iterations, s.energy, s.lower_bound,
              100 * (s.energy - s.lower_bound) / std::abs(s.energy));
  std::vector<float> cost(m.graph.edges.size(), 0.0f);
  const std::vector<int> tree = spanning_tree(m.graph, cost);
  double best_tree = 1e30, best_tree_cpu = 1e30;
  MrfSolution t;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    t = solve_tree(m, tree);
    best_tree = std::min(best_tree, seconds_since(t0));
    best_tree_cpu = std::min(best_tree_cpu, cpu_seconds() - c0);
  }
  std::printf("| %s | tree DP (a spanning tree; full-grid energy) | %.3f s | %.3f s | | %.6g | %.6g | %.3g%% |\n",
              name.c_str(), best_tree, best_tree_cpu, t.energy, t.lower_bound,
              100 * (t.energy - t.lower_bound) / std::abs(t.energy));
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 10;
  std::printf("| grid x labels, model | solver | wall | CPU | CPU per iteration | energy | bound | gap |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (const auto& [nx, ny, nz] : {std::array{20, 20, 15}, std::array{40, 40, 30}}) {
    const std::string shape = std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) + "x31";
    run(shape + ", displacement squared L2", registration_like(nx, ny, nz, Norm::squared_l2), iterations);
    run(shape + ", displacement L1", registration_like(nx, ny, nz, Norm::l1), iterations);
    run(shape + ", per-axis tables", as_axis_tables(registration_like(nx, ny, nz, Norm::squared_l2)), iterations);
  }
}
