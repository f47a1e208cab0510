#include "nodes/register/mrf_messages.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mf::nodes::registration {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// out[b] = min_a h[a] + w rows[a][b]: one row per sender label, contiguous over b so the loop vectorises.
void min_plus_rows(const float* __restrict h, int L, int S, const float* __restrict rows, float w,
                   float* __restrict out) {
  std::fill(out, out + S, kInf);
  for (int a = 0; a < L; ++a) {
    const float ha = h[a];
    const float* __restrict row = rows + std::size_t(a) * S;
    for (int b = 0; b < S; ++b) out[b] = std::min(out[b], ha + w * row[b]);
  }
}

void min_plus_l1(const float* __restrict h, int L, int S, const float* __restrict dx, const float* __restrict dy,
                 const float* __restrict dz, const float delta[3], float w, float* __restrict out) {
  std::fill(out, out + S, kInf);
  for (int a = 0; a < L; ++a) {
    const float ha = h[a], ex = delta[0] + dx[a], ey = delta[1] + dy[a], ez = delta[2] + dz[a];
    for (int b = 0; b < S; ++b) {
      const float t = std::abs(ex - dx[b]) + std::abs(ey - dy[b]) + std::abs(ez - dz[b]);
      out[b] = std::min(out[b], ha + w * t);
    }
  }
}

}  // namespace

MessageKernel::MessageKernel(const Mrf& mrf)
    : mrf_(mrf), num_labels_(mrf.num_labels), stride_((mrf.num_labels + 7) / 8 * 8) {
  const int L = num_labels_, S = stride_;
  if ((table_ = std::get_if<TablePairwise>(&mrf.pairwise))) {
    const std::size_t kinds = table_->tables.size() / (std::size_t(L) * L);
    rows_.assign(kinds * 2 * L * S, 0.0f);
    for (std::size_t k = 0; k < kinds; ++k) {
      const float* t = table_->tables.data() + k * L * L;
      float* forward = rows_.data() + k * 2 * L * S;
      float* backward = forward + std::size_t(L) * S;
      for (int a = 0; a < L; ++a)
        for (int b = 0; b < L; ++b) {
          forward[std::size_t(a) * S + b] = t[a * L + b];
          backward[std::size_t(b) * S + a] = t[a * L + b];
        }
    }
  } else {
    displacement_ = &std::get<DisplacementPairwise>(mrf.pairwise);
    columns_.assign(3 * std::size_t(S), 0.0f);
    for (int l = 0; l < L; ++l)
      for (int k = 0; k < 3; ++k) columns_[k * S + l] = displacement_->labels[l][k];
    if (displacement_->norm == Norm::squared_l2) {
      rows_.assign(std::size_t(L) * S, 0.0f);
      for (int a = 0; a < L; ++a)
        for (int b = 0; b < L; ++b) {
          float s = 0;
          for (int k = 0; k < 3; ++k) {
            const float v = displacement_->labels[a][k] - displacement_->labels[b][k];
            s += v * v;
          }
          rows_[std::size_t(a) * S + b] = s;
        }
    }
  }
}

void MessageKernel::send(int edge, int from, const float* h, float* out) const {
  const int L = num_labels_, S = stride_;
  if (table_) {
    const std::size_t kind = mrf_.graph.edge_kind.empty() ? 0 : std::size_t(mrf_.graph.edge_kind[edge]);
    const float* rows = rows_.data() + (kind * 2 + std::size_t(from)) * L * S;
    min_plus_rows(h, L, S, rows, table_->edge_weight[edge], out);
    std::fill(out + L, out + S, kInf);
    return;
  }
  const DisplacementPairwise& d = *displacement_;
  const auto& us = d.node_offset[mrf_.graph.edges[edge][from]];
  const auto& ur = d.node_offset[mrf_.graph.edges[edge][1 - from]];
  // rho is symmetric, so the sender's offset minus the receiver's serves both directions.
  const float delta[3] = {us[0] - ur[0], us[1] - ur[1], us[2] - ur[2]};
  const float w = d.edge_weight[edge];
  const float* c = columns_.data();
  if (d.norm == Norm::squared_l2) {
    // |delta + d_a - d_b|^2 = |delta|^2 + 2 delta.d_a - 2 delta.d_b + |d_a - d_b|^2: the last term is one
    // table for all edges, the others are linear, so the edge's own table never has to be formed and the
    // inner loop is the table loop (a third of the operations of the difference written out).
    const float dd = delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2];
    // The sender's shifted costs: on the stack for registration's label counts (6n + 1, n <= 20).
    float local[256];
    std::vector<float> heap;
    float* shifted = local;
    if (S > 256) heap.resize(std::size_t(S)), shifted = heap.data();
    for (int a = 0; a < L; ++a)
      shifted[a] = h[a] + w * (dd + 2 * (delta[0] * c[a] + delta[1] * c[S + a] + delta[2] * c[2 * S + a]));
    min_plus_rows(shifted, L, S, rows_.data(), w, out);
    for (int b = 0; b < S; ++b)
      out[b] -= 2 * w * (delta[0] * c[b] + delta[1] * c[S + b] + delta[2] * c[2 * S + b]);
  } else {
    min_plus_l1(h, L, S, c, c + S, c + 2 * S, delta, w, out);
  }
  if (std::isfinite(d.truncation)) {
    // min_a h[a] + w min(rho, T) = min(min_a h[a] + w rho, min_a h[a] + w T) for w >= 0.
    const float cap = *std::min_element(h, h + L) + w * d.truncation;
    for (int b = 0; b < S; ++b) out[b] = std::min(out[b], cap);
  }
  std::fill(out + L, out + S, kInf);
}

void MessageKernel::add_costs(int edge, int from, int a, float* acc) const {
  const int L = num_labels_, S = stride_;
  if (table_) {
    const std::size_t kind = mrf_.graph.edge_kind.empty() ? 0 : std::size_t(mrf_.graph.edge_kind[edge]);
    const float* row = rows_.data() + ((kind * 2 + std::size_t(from)) * L + std::size_t(a)) * S;
    const float w = table_->edge_weight[edge];
    for (int b = 0; b < L; ++b) acc[b] += w * row[b];
    return;
  }
  const DisplacementPairwise& d = *displacement_;
  const auto& us = d.node_offset[mrf_.graph.edges[edge][from]];
  const auto& ur = d.node_offset[mrf_.graph.edges[edge][1 - from]];
  const float* dx = columns_.data();
  const float *dy = dx + S, *dz = dy + S;
  const float ex = us[0] - ur[0] + dx[a], ey = us[1] - ur[1] + dy[a], ez = us[2] - ur[2] + dz[a];
  const float w = d.edge_weight[edge], cap = d.truncation;
  if (d.norm == Norm::squared_l2) {
    for (int b = 0; b < L; ++b) {
      const float x = ex - dx[b], y = ey - dy[b], z = ez - dz[b];
      acc[b] += w * std::min(x * x + y * y + z * z, cap);
    }
  } else {
    for (int b = 0; b < L; ++b)
      acc[b] += w * std::min(std::abs(ex - dx[b]) + std::abs(ey - dy[b]) + std::abs(ez - dz[b]), cap);
  }
}

}  // namespace mf::nodes::registration
