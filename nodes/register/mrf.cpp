#include "nodes/register/mrf.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "framework/error.h"

namespace mf::nodes::registration {
namespace {

constexpr const char* kHelp =
    "build the MRF with one unary row per node, one weight per edge and labels in [0, num_labels)";

[[noreturn]] void fail(const std::string& what) { throw Error("mrf: " + what, kHelp); }

std::string count(std::size_t n) { return std::to_string(n); }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double rho(Norm norm, double x, double y, double z) {
  return norm == Norm::squared_l2 ? x * x + y * y + z * z : std::abs(x) + std::abs(y) + std::abs(z);
}

bool all_finite(std::span<const float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

void validate_table(const Mrf& mrf, const TablePairwise& t) {
  const std::size_t L = std::size_t(mrf.num_labels), edges = mrf.graph.edges.size();
  if (t.tables.size() % (L * L) != 0)
    fail("tables has " + count(t.tables.size()) + " values, not a multiple of " + count(L) + " x " + count(L));
  const std::size_t num_tables = t.tables.size() / (L * L);
  if (t.edge_weight.size() != edges)
    fail("edge_weight has " + count(t.edge_weight.size()) + " values for " + count(edges) + " edges");
  for (std::size_t e = 0; e < mrf.graph.edge_kind.size(); ++e) {
    const int kind = mrf.graph.edge_kind[e];
    if (kind < 0 || std::size_t(kind) >= num_tables)
      fail("edge " + count(e) + " uses table " + std::to_string(kind) + " of " + count(num_tables));
  }
  if (mrf.graph.edge_kind.empty() && edges > 0 && num_tables == 0) fail("tables is empty");
  if (!all_finite(t.tables)) fail("tables holds a non-finite cost");
  if (!all_finite(t.edge_weight)) fail("edge_weight holds a non-finite weight");
}

void validate_displacement(const Mrf& mrf, const DisplacementPairwise& d) {
  const std::size_t edges = mrf.graph.edges.size();
  if (d.labels.size() != std::size_t(mrf.num_labels))
    fail("labels has " + count(d.labels.size()) + " vectors for " + count(mrf.num_labels) + " labels");
  if (d.node_offset.size() != std::size_t(mrf.graph.num_nodes))
    fail("node_offset has " + count(d.node_offset.size()) + " vectors for " + count(mrf.graph.num_nodes) + " nodes");
  if (d.edge_weight.size() != edges)
    fail("edge_weight has " + count(d.edge_weight.size()) + " values for " + count(edges) + " edges");
  auto finite3 = [](const std::array<float, 3>& v) { return std::isfinite(v[0] + v[1] + v[2]); };
  if (!std::all_of(d.labels.begin(), d.labels.end(), finite3)) fail("labels holds a non-finite vector");
  if (!std::all_of(d.node_offset.begin(), d.node_offset.end(), finite3))
    fail("node_offset holds a non-finite vector");
  for (float w : d.edge_weight)
    if (!(std::isfinite(w) && w >= 0)) fail("edge_weight holds " + number(w) + ", below 0 or not finite");
  if (!(d.truncation >= 0)) fail("truncation " + number(d.truncation) + " is below 0");
}

}  // namespace

MrfGraph grid_graph(int nx, int ny, int nz) {
  // 1e8 nodes keeps every edge and message index within int; control grids are far smaller.
  if (nx < 1 || ny < 1 || nz < 1 || double(nx) * ny * nz > 1e8)
    throw Error("mrf: grid " + std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz) +
                    " has a dimension below 1 or more than 1e8 nodes",
                "give each axis at least one node and at most 1e8 nodes in all");
  MrfGraph g;
  g.num_nodes = nx * ny * nz;
  g.edges.reserve(3 * std::size_t(g.num_nodes));
  g.edge_kind.reserve(3 * std::size_t(g.num_nodes));
  const int stride[3] = {1, nx, nx * ny};
  // 512 nodes a block: a TRW-S visit of one is a few hundred microseconds, well above a thread hand-off.
  constexpr int kBlock = 8;
  const int bx = (nx + kBlock - 1) / kBlock, by = (ny + kBlock - 1) / kBlock;
  g.block.resize(std::size_t(g.num_nodes));
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const int p = x + nx * (y + ny * z);
        g.block[p] = x / kBlock + bx * (y / kBlock + by * (z / kBlock));
        const bool has_next[3] = {x + 1 < nx, y + 1 < ny, z + 1 < nz};
        for (int axis = 0; axis < 3; ++axis)
          if (has_next[axis]) {
            g.edges.push_back({p, p + stride[axis]});
            g.edge_kind.push_back(axis);
          }
      }
  return g;
}

void validate(const Mrf& mrf) {
  const MrfGraph& g = mrf.graph;
  if (g.num_nodes < 1) fail("graph has no nodes");
  if (mrf.num_labels < 1) fail("num_labels is " + std::to_string(mrf.num_labels) + ", below 1");
  if (mrf.unary.size() != std::size_t(g.num_nodes) * std::size_t(mrf.num_labels))
    fail("unary has " + count(mrf.unary.size()) + " values, expected " + count(g.num_nodes) + " nodes x " +
         count(mrf.num_labels) + " labels");
  if (!all_finite(mrf.unary)) fail("unary holds a non-finite cost");
  if (!g.edge_kind.empty() && g.edge_kind.size() != g.edges.size())
    fail("edge_kind has " + count(g.edge_kind.size()) + " values for " + count(g.edges.size()) + " edges");
  if (!g.block.empty() && g.block.size() != std::size_t(g.num_nodes))
    fail("block has " + count(g.block.size()) + " values for " + count(g.num_nodes) + " nodes");
  for (int b : g.block)
    if (b < 0 || b >= g.num_nodes) fail("block id " + std::to_string(b) + " is outside [0, " + count(g.num_nodes) + ")");
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const auto [p, q] = g.edges[e];
    if (p < 0 || q < 0 || p >= g.num_nodes || q >= g.num_nodes || p == q)
      fail("edge " + count(e) + " (" + std::to_string(p) + ", " + std::to_string(q) + ") is a loop or leaves the " +
           count(g.num_nodes) + " nodes");
  }
  if (const auto* t = std::get_if<TablePairwise>(&mrf.pairwise)) validate_table(mrf, *t);
  else validate_displacement(mrf, std::get<DisplacementPairwise>(mrf.pairwise));
}

double pairwise_cost(const Mrf& mrf, int edge, int a, int b) {
  if (const auto* t = std::get_if<TablePairwise>(&mrf.pairwise)) {
    const std::size_t kind = mrf.graph.edge_kind.empty() ? 0 : std::size_t(mrf.graph.edge_kind[edge]);
    const std::size_t L = std::size_t(mrf.num_labels);
    return double(t->edge_weight[edge]) * t->tables[(kind * L + std::size_t(a)) * L + std::size_t(b)];
  }
  const auto& d = std::get<DisplacementPairwise>(mrf.pairwise);
  const auto [p, q] = mrf.graph.edges[edge];
  double v[3];
  for (int k = 0; k < 3; ++k)
    v[k] = (double(d.node_offset[p][k]) + d.labels[a][k]) - (double(d.node_offset[q][k]) + d.labels[b][k]);
  return double(d.edge_weight[edge]) * std::min(rho(d.norm, v[0], v[1], v[2]), double(d.truncation));
}

double energy(const Mrf& mrf, std::span<const int> labels) {
  if (labels.size() != std::size_t(mrf.graph.num_nodes))
    throw Error("mrf: labelling has " + count(labels.size()) + " labels for " + count(mrf.graph.num_nodes) +
                    " nodes",
                "give one label per node");
  double e = 0;
  for (int p = 0; p < mrf.graph.num_nodes; ++p) {
    if (labels[p] < 0 || labels[p] >= mrf.num_labels)
      throw Error("mrf: node " + std::to_string(p) + " has label " + std::to_string(labels[p]) + ", outside [0, " +
                      std::to_string(mrf.num_labels) + ")",
                  "give each node a label in [0, num_labels)");
    e += mrf.unary[std::size_t(p) * mrf.num_labels + labels[p]];
  }
  for (std::size_t k = 0; k < mrf.graph.edges.size(); ++k) {
    const auto [p, q] = mrf.graph.edges[k];
    e += pairwise_cost(mrf, int(k), labels[p], labels[q]);
  }
  return e;
}

}  // namespace mf::nodes::registration
