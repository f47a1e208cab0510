#include "nodes/mesh/repair_energy.h"

#include <algorithm>
#include <cmath>

namespace mf::nodes::mesh {

namespace {

// The k schedule (thesis: "the parameter k is increased during the optimization process"). t is a
// corner Jacobian over its element's scale (about 1 for a good element) or a Jacobian ratio, so k is
// dimensionless: at k = 8 every corner of a tangle pulls (weights exp(-k t) within e^-8 of each other
// over a unit range of t), at k = 256 only the worst ones do, close to maximising the smallest t.
// Start and growth were chosen on the face mesh under random smooth fields (docs/mesh.md).
constexpr double kStartK = 8.0;
constexpr double kMaxK = 256.0;
constexpr double kGrowthPerStep = 1.1;  // after an accepted step
constexpr double kGrowthOnStall = 4.0;  // when no step along the gradient improves the energy
// A node whose gradient is at least this fraction of the largest takes a full step, the others a
// proportional one: a positive diagonal scaling of the gradient (still an ascent direction) that lets a
// large region move all its bad spots at once instead of one at a time (16 face-mesh tangles: 10
// regions left unfixed with plain gradient steps, 1 with this).
constexpr double kFullStepFraction = 0.1;
// Step halvings tried before a gradient direction is given up (0.1 mm / 2^8 = 0.0004 mm).
constexpr int kHalvings = 8;
// The quality phase goes on to JR >= jr_min + kJrMargin, so that writing coordinates to 6-7 significant
// digits (Abaqus .inp, FEBio) cannot push a repaired element back under jr_min.
constexpr double kJrMargin = 0.002;

Point3 sub(const Point3& a, const Point3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point3 cross(const Point3& a, const Point3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Point3& a, const Point3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// One corner's Jacobian det(u, v, w), u = x_a - x_i etc., and its gradient w.r.t. the four nodes
// (i, a, b, c): d/dx_a = v x w, d/dx_b = w x u, d/dx_c = u x v, d/dx_i = minus their sum.
struct Corner {
  std::array<std::int32_t, 4> node;
  std::array<Point3, 4> grad;
  double det;
};

Corner corner(const std::vector<Point3>& x, const std::int32_t* nodes, int i, const int (&n)[3]) {
  Corner c;
  c.node = {nodes[i], nodes[n[0]], nodes[n[1]], nodes[n[2]]};
  const Point3 u = sub(x[c.node[1]], x[c.node[0]]), v = sub(x[c.node[2]], x[c.node[0]]),
               w = sub(x[c.node[3]], x[c.node[0]]);
  c.grad[1] = cross(v, w);
  c.grad[2] = cross(w, u);
  c.grad[3] = cross(u, v);
  for (int a = 0; a < 3; ++a) c.grad[0][a] = -(c.grad[1][a] + c.grad[2][a] + c.grad[3][a]);
  c.det = dot(u, c.grad[1]);
  return c;
}

double edge_scale(const std::vector<Point3>& x, CellType type, std::span<const std::int32_t> nodes) {
  // mean length of the edges met at the corners, cubed: a corner Jacobian's natural unit
  double sum = 0;
  int count = 0;
  const auto table = corner_neighbours(type);
  for (std::size_t i = 0; i < table.size(); ++i)
    for (int j = 0; j < 3; ++j) {
      const Point3 e = sub(x[nodes[table[i][j]]], x[nodes[i]]);
      sum += std::sqrt(dot(e, e));
      ++count;
    }
  const double mean = count ? sum / count : 0.0;
  return std::max(mean * mean * mean, std::numeric_limits<double>::min());  // all nodes in one point: t = 0
}

}  // namespace

void RegionProblem::add_element(CellType type, std::span<const std::int32_t> local_nodes) {
  types.push_back(type);
  nodes.insert(nodes.end(), local_nodes.begin(), local_nodes.end());
  offsets.push_back(static_cast<std::int32_t>(nodes.size()));
  scale.push_back(edge_scale(x, type, local_nodes));
}

bool RegionState::better_than(const RegionState& o) const {
  if (invalid != o.invalid) return invalid < o.invalid;
  if (poor != o.poor) return poor < o.poor;
  return jr_min > o.jr_min;
}

double region_energy(const RegionProblem& p, const std::vector<Point3>& x, RepairPhase phase, double k,
                     double jr_min, std::vector<Point3>* ascent, RegionState* state) {
  const std::size_t elements = p.types.size();
  // Pass 1: every corner's t, and the smallest (the log-sum-exp shift).
  std::vector<std::array<Corner, 8>> corners(elements);
  std::vector<std::array<double, 8>> t(elements);
  std::vector<double> largest(elements);
  double t_min = std::numeric_limits<double>::infinity();
  RegionState s;
  for (std::size_t e = 0; e < elements; ++e) {
    const auto table = corner_neighbours(p.types[e]);
    const std::int32_t* nodes = p.nodes.data() + p.offsets[e];
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (std::size_t i = 0; i < table.size(); ++i) {
      corners[e][i] = corner(x, nodes, static_cast<int>(i), table[i]);
      lo = std::min(lo, corners[e][i].det);
      hi = std::max(hi, std::abs(corners[e][i].det));
    }
    // the element's JR as jacobian.h defines it (min / max |det|); a degenerate element counts as 0
    const double jr = hi > 0 ? lo / hi : 0.0;
    s.invalid += lo <= 0;
    s.poor += jr < jr_min;
    s.jr_min = std::min(s.jr_min, jr);
    largest[e] = hi > 0 ? hi : 1e-300;
    const double unit = phase == RepairPhase::Regularity ? p.scale[e] : largest[e];
    for (std::size_t i = 0; i < table.size(); ++i) {
      t[e][i] = corners[e][i].det / unit;
      t_min = std::min(t_min, t[e][i]);
    }
  }
  if (state) *state = s;
  if (ascent) ascent->assign(p.movable, Point3{0, 0, 0});

  // Pass 2: sum_j exp(-k (t_j - t_min)) and, with weights w_j, the ascent direction sum_j w_j dt_j/dx.
  // Maximising sum_j Psi_k(JR_j) = sum_j 1 - exp(k jr_min) exp(-k JR_j) is minimising sum_j exp(-k JR_j):
  // the threshold jr_min only scales the energy, it enters through the stopping test.
  double sum = 0;
  for (std::size_t e = 0; e < elements; ++e) {
    const int count = static_cast<int>(corner_neighbours(p.types[e]).size());
    std::array<double, 8> coefficient{};
    int argmax = 0;
    double weighted_t = 0;
    for (int i = 0; i < count; ++i) {
      const double w = std::exp(-k * (t[e][i] - t_min));
      sum += w;
      weighted_t += w * t[e][i];
      coefficient[i] = w;
      if (std::abs(corners[e][i].det) > std::abs(corners[e][argmax].det)) argmax = i;
    }
    if (!ascent) continue;
    if (phase == RepairPhase::Regularity) {
      for (int i = 0; i < count; ++i) coefficient[i] /= p.scale[e];
    } else {
      // t_j = J_j / M, M = |J_m|: dt_j = dJ_j / M - t_j sign(J_m) dJ_m / M (the max taken where it is)
      const double m = largest[e];
      for (int i = 0; i < count; ++i) coefficient[i] /= m;
      coefficient[argmax] -= (corners[e][argmax].det < 0 ? -1.0 : 1.0) * weighted_t / m;
    }
    for (int i = 0; i < count; ++i)
      for (int a = 0; a < 4; ++a) {
        const auto n = static_cast<std::size_t>(corners[e][i].node[a]);
        if (n >= p.movable) continue;
        for (int d = 0; d < 3; ++d) (*ascent)[n][d] += coefficient[i] * corners[e][i].grad[a][d];
      }
  }
  return -k * t_min + std::log(sum);
}

namespace {

bool done(const RegionState& s, double jr_min) { return s.invalid == 0 && s.jr_min >= jr_min + kJrMargin; }

// The projected ascent direction scaled so that no node moves by more than 1 and those with a gradient
// of at least kFullStepFraction of the largest move by exactly 1; false when it is zero.
bool unit_direction(const RegionProblem& p, std::vector<Point3>& d) {
  double largest = 0;
  for (std::size_t n = 0; n < p.movable; ++n) {
    const auto& m = p.projector[n];
    const Point3 g = d[n];
    for (int r = 0; r < 3; ++r) d[n][r] = m[3 * r] * g[0] + m[3 * r + 1] * g[1] + m[3 * r + 2] * g[2];
    largest = std::max(largest, std::sqrt(dot(d[n], d[n])));
  }
  if (!(largest > 0) || !std::isfinite(largest)) return false;
  for (auto& v : d) {
    const double scale = std::max(std::sqrt(dot(v, v)), kFullStepFraction * largest);
    for (auto& c : v) c /= scale;
  }
  return true;
}

}  // namespace

RegionOutcome optimise_region(RegionProblem& p, const RepairSchedule& s, int budget) {
  RegionOutcome out;
  region_energy(p, p.x, RepairPhase::Regularity, kStartK, s.jr_min, nullptr, &out.start);
  out.best = out.start;
  std::vector<Point3> best_x = p.x, x = p.x, trial = p.x, direction;
  RepairPhase phase = out.start.invalid > 0 ? RepairPhase::Regularity : RepairPhase::Quality;
  double k = kStartK, step = s.max_step_mm;
  while (out.iterations < budget && !done(out.best, s.jr_min) && p.movable > 0) {
    ++out.iterations;
    const double energy = region_energy(p, x, phase, k, s.jr_min, &direction, nullptr);
    bool accepted = false;
    RegionState state;
    if (unit_direction(p, direction)) {
      // backtracking from twice the last accepted step, never beyond max_step_mm (thesis: 0.1 mm)
      step = std::min(s.max_step_mm, 2 * step);
      for (int h = 0; h <= kHalvings && !accepted; ++h, step /= 2) {
        for (std::size_t n = 0; n < p.movable; ++n)
          for (int a = 0; a < 3; ++a) trial[n][a] = x[n][a] + step * direction[n][a];
        accepted = region_energy(p, trial, phase, k, s.jr_min, nullptr, &state) < energy;
        if (accepted) break;
      }
    }
    if (!accepted) {
      if (k >= kMaxK) break;  // a maximum of the sharpest energy: stalled
      k = std::min(kMaxK, k * kGrowthOnStall);
      step = s.max_step_mm;
      continue;
    }
    std::copy(trial.begin(), trial.begin() + static_cast<std::ptrdiff_t>(p.movable), x.begin());
    if (state.better_than(out.best)) {
      out.best = state;
      std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(p.movable), best_x.begin());
    }
    k = std::min(kMaxK, k * kGrowthPerStep);
    if (phase == RepairPhase::Regularity && state.invalid == 0) {
      phase = RepairPhase::Quality;  // thesis step 4 after step 3
      k = kStartK;
    }
  }
  p.x = std::move(best_x);
  return out;
}

}  // namespace mf::nodes::mesh
