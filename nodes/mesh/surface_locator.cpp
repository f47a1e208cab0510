#include "nodes/mesh/surface_locator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/context.h"
#include "framework/error.h"

namespace mf::nodes::mesh {

namespace {

using P = std::array<double, 3>;
constexpr int kLeafSize = 4;
constexpr std::int32_t kParallelBuild = 1 << 14;  // triangles below which a subtree is built on one thread

// Nodes of a subtree over `count` triangles (median splits down to kLeafSize): where a node's right child
// starts in pre-order, known before its left subtree is built.
std::int32_t tree_size(std::int32_t count) {
  return count <= kLeafSize ? 1 : 1 + tree_size(count / 2) + tree_size(count - count / 2);
}

P sub(const P& a, const P& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P add_scaled(const P& a, const P& d, double t) { return {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]}; }
double dot(const P& a, const P& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
P cross(const P& a, const P& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const P& a) { return std::sqrt(dot(a, a)); }
void accumulate(P& into, const P& v, double w) {
  for (int d = 0; d < 3; ++d) into[d] += w * v[d];
}

// Closest point of segment [a, b] to p, and its parameter t in [0, 1].
double segment_parameter(const P& p, const P& a, const P& b) {
  const P ab = sub(b, a);
  const double len2 = dot(ab, ab);
  return len2 > 0 ? std::clamp(dot(sub(p, a), ab) / len2, 0.0, 1.0) : 0.0;
}

TrianglePoint on_edge(const P& a, const P& b, double t, TriangleFeature edge, TriangleFeature at_a, TriangleFeature at_b) {
  if (t <= 0) return {a, at_a};
  if (t >= 1) return {b, at_b};
  return {add_scaled(a, sub(b, a), t), edge};
}

// A triangle of no area: the nearest of its three edges.
TrianglePoint closest_on_degenerate(const P& p, const P& a, const P& b, const P& c) {
  using F = TriangleFeature;
  const TrianglePoint candidates[3] = {on_edge(a, b, segment_parameter(p, a, b), F::EdgeAB, F::VertexA, F::VertexB),
                                       on_edge(b, c, segment_parameter(p, b, c), F::EdgeBC, F::VertexB, F::VertexC),
                                       on_edge(c, a, segment_parameter(p, c, a), F::EdgeCA, F::VertexC, F::VertexA)};
  const TrianglePoint* best = &candidates[0];
  for (const auto& q : candidates)
    if (dot(sub(p, q.point), sub(p, q.point)) < dot(sub(p, best->point), sub(p, best->point))) best = &q;
  return *best;
}

double box_distance2(const P& p, const P& lo, const P& hi) {
  double d2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double e = std::max({lo[d] - p[d], 0.0, p[d] - hi[d]});
    d2 += e * e;
  }
  return d2;
}

// The angle at corner a of triangle (a, b, c), radians.
double corner_angle(const P& a, const P& b, const P& c) {
  const P u = sub(b, a), v = sub(c, a);
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

}  // namespace

TrianglePoint closest_on_triangle(const P& p, const P& a, const P& b, const P& c) {
  // Ericson's Voronoi-region walk; each division is guarded so a sliver cannot divide by zero.
  using F = TriangleFeature;
  const P ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {a, F::VertexA};
  const P bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {b, F::VertexB};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) return {add_scaled(a, ab, d1 / (d1 - d3)), F::EdgeAB};
  const P cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {c, F::VertexC};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) return {add_scaled(a, ac, d2 / (d2 - d6)), F::EdgeCA};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0)
    return {add_scaled(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))), F::EdgeBC};
  const double sum = va + vb + vc;
  if (!(sum > 0)) return closest_on_degenerate(p, a, b, c);
  P q = add_scaled(a, ab, vb / sum);
  return {add_scaled(q, ac, vc / sum), F::Face};
}

SurfaceLocator::SurfaceLocator(const Surface& s) {
  const auto n_points = static_cast<std::int64_t>(s.points.size());
  if (s.triangles.empty())
    throw Error("the surface has no triangles", "give a non-empty surface (e.g. image.isosurface at a threshold the image crosses)");
  if (s.triangles.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2))
    throw Error("the surface has too many triangles (" + std::to_string(s.triangles.size()) + ")",
                "decimate it below a billion triangles");
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    for (const auto v : s.triangles[t])
      if (v < 0 || v >= n_points)
        throw Error("surface triangle " + std::to_string(t) + " uses point " + std::to_string(v) + " of " +
                        std::to_string(n_points),
                    "the surface is corrupt; write it again");

  // Pseudo-normals (Baerentzen & Aanaes 2005): face normals, their angle-weighted sum at vertices and
  // their plain sum at edges; the sign of (p - q) . N at the nearest point q is then the inside test.
  const std::size_t n = s.triangles.size();
  face_normal_.resize(n);
  vertex_normal_.assign(s.points.size(), {0, 0, 0});
  std::vector<P> angles(n);  // each triangle's corner angles at a, b, c
  parallel_for(0, static_cast<std::int64_t>(n), 4096, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t t = lo; t < hi; ++t) {
      const auto& tri = s.triangles[t];
      const P &a = s.points[tri[0]], &b = s.points[tri[1]], &c = s.points[tri[2]];
      P nf = cross(sub(b, a), sub(c, a));
      const double len = norm(nf);
      face_normal_[t] = len > 0 ? P{nf[0] / len, nf[1] / len, nf[2] / len} : P{0, 0, 0};
      angles[t] = {corner_angle(a, b, c), corner_angle(b, c, a), corner_angle(c, a, b)};
    }
  });
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) accumulate(vertex_normal_[s.triangles[t][k]], face_normal_[t], angles[t][k]);
  struct EdgeUse {
    std::int64_t lo, hi;
    std::int32_t triangle;
    int local;
  };
  // The edge uses ordered by (lo, hi): bucketed by lo (a counting sort), then each bucket (a vertex's few
  // edges) sorted by hi; a comparison sort of the ~10^6 uses of a head's skin took most of the build.
  std::vector<std::int64_t> bucket(s.points.size() + 1, 0);
  for (std::size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) ++bucket[std::min(s.triangles[t][e], s.triangles[t][(e + 1) % 3]) + 1];
  for (std::size_t v = 0; v < s.points.size(); ++v) bucket[v + 1] += bucket[v];
  std::vector<EdgeUse> uses(3 * n);
  {
    std::vector<std::int64_t> next(bucket.begin(), bucket.end() - 1);
    for (std::size_t t = 0; t < n; ++t)
      for (int e = 0; e < 3; ++e) {
        const auto u = s.triangles[t][e], v = s.triangles[t][(e + 1) % 3];
        const auto lo = std::min(u, v);
        uses[static_cast<std::size_t>(next[lo]++)] = {lo, std::max(u, v), static_cast<std::int32_t>(t), e};
      }
  }
  for (std::size_t v = 0; v < s.points.size(); ++v)
    std::sort(uses.begin() + bucket[v], uses.begin() + bucket[v + 1], [](const EdgeUse& x, const EdgeUse& y) {
      return x.hi != y.hi ? x.hi < y.hi : x.triangle < y.triangle;
    });
  edge_of_.resize(n);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    P sum{0, 0, 0};
    for (; j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi; ++j)
      accumulate(sum, face_normal_[uses[j].triangle], 1.0);
    const auto id = static_cast<std::int32_t>(edge_normal_.size());
    edge_normal_.push_back(sum);
    for (std::size_t k = i; k < j; ++k) edge_of_[uses[k].triangle][uses[k].local] = id;
    i = j;
  }

  std::vector<Item> items(n);
  corners_.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = s.triangles[t];
    corners_[t] = {s.points[tri[0]], s.points[tri[1]], s.points[tri[2]]};
    for (int d = 0; d < 3; ++d) items[t].centroid[d] = (corners_[t][0][d] + corners_[t][1][d] + corners_[t][2][d]) / 3;
    items[t].triangle = static_cast<std::int32_t>(t);
  }
  nodes_.resize(static_cast<std::size_t>(tree_size(static_cast<std::int32_t>(n))));
  build(0, 0, static_cast<std::int32_t>(n), items);
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) order_[i] = items[i].triangle;
  std::vector<std::array<P, 3>> ordered(n);
  for (std::size_t i = 0; i < n; ++i) ordered[i] = corners_[order_[i]];
  corners_ = std::move(ordered);
  vertex_index_.resize(n);
  for (std::size_t i = 0; i < n; ++i) vertex_index_[i] = s.triangles[order_[i]];
}

void SurfaceLocator::build(std::int32_t id, std::int32_t first, std::int32_t count, std::vector<Item>& items) {
  Node node;
  node.lo.fill(std::numeric_limits<double>::infinity());
  node.hi.fill(-std::numeric_limits<double>::infinity());
  if (count <= kLeafSize) {
    for (std::int32_t i = first; i < first + count; ++i)
      for (const auto& corner : corners_[items[i].triangle])
        for (int d = 0; d < 3; ++d) node.lo[d] = std::min(node.lo[d], corner[d]), node.hi[d] = std::max(node.hi[d], corner[d]);
    node.first = first;
    node.count = count;
    nodes_[id] = node;
    return;
  }
  P clo = node.lo, chi = node.hi;
  for (std::int32_t i = first; i < first + count; ++i)
    for (int d = 0; d < 3; ++d) clo[d] = std::min(clo[d], items[i].centroid[d]), chi[d] = std::max(chi[d], items[i].centroid[d]);
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (chi[d] - clo[d] > chi[axis] - clo[axis]) axis = d;
  const std::int32_t half = count / 2;
  std::nth_element(items.begin() + first, items.begin() + first + half, items.begin() + first + count,
                   [axis](const Item& x, const Item& y) { return x.centroid[axis] < y.centroid[axis]; });
  node.left = id + 1;
  node.right = id + 1 + tree_size(half);
  auto left = [&] { build(node.left, first, half, items); };
  auto right = [&] { build(node.right, first + half, count - half, items); };
  // The two halves own disjoint items and node ranges: large ones are built at once.
  if (count >= kParallelBuild) parallel_invoke(left, right);
  else left(), right();
  for (const std::int32_t c : {node.left, node.right})
    for (int d = 0; d < 3; ++d) node.lo[d] = std::min(node.lo[d], nodes_[c].lo[d]), node.hi[d] = std::max(node.hi[d], nodes_[c].hi[d]);
  nodes_[id] = node;
}

SurfaceHit SurfaceLocator::nearest(const P& p) const {
  double best2 = std::numeric_limits<double>::infinity();
  std::int32_t best_at = -1;
  TrianglePoint best{};
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(p, node.lo, node.hi) >= best2) continue;
    if (node.count > 0) {
      for (std::int32_t i = node.first; i < node.first + node.count; ++i) {
        const auto& c = corners_[i];
        const auto q = closest_on_triangle(p, c[0], c[1], c[2]);
        const P d = sub(p, q.point);
        const double d2 = dot(d, d);
        if (d2 < best2) best2 = d2, best_at = i, best = q;
      }
      continue;
    }
    // Visit the nearer child first (pushed last), so the bound tightens early.
    const double dl = box_distance2(p, nodes_[node.left].lo, nodes_[node.left].hi);
    const double dr = box_distance2(p, nodes_[node.right].lo, nodes_[node.right].hi);
    const bool left_first = dl <= dr;
    const std::int32_t near_child = left_first ? node.left : node.right, far_child = left_first ? node.right : node.left;
    if ((left_first ? dr : dl) < best2) stack[top++] = far_child;
    if ((left_first ? dl : dr) < best2) stack[top++] = near_child;
  }
  const std::int32_t t = order_[best_at];
  P normal{};
  using F = TriangleFeature;
  switch (best.feature) {
    case F::Face: normal = face_normal_[t]; break;
    case F::EdgeAB: normal = edge_normal_[edge_of_[t][0]]; break;
    case F::EdgeBC: normal = edge_normal_[edge_of_[t][1]]; break;
    case F::EdgeCA: normal = edge_normal_[edge_of_[t][2]]; break;
    case F::VertexA: normal = vertex_normal_[vertex_index_[best_at][0]]; break;
    case F::VertexB: normal = vertex_normal_[vertex_index_[best_at][1]]; break;
    case F::VertexC: normal = vertex_normal_[vertex_index_[best_at][2]]; break;
  }
  SurfaceHit hit;
  hit.distance = std::sqrt(best2);
  hit.point = best.point;
  hit.triangle = t;
  hit.signed_distance = dot(sub(p, best.point), normal) < 0 ? -hit.distance : hit.distance;
  return hit;
}

}  // namespace mf::nodes::mesh
