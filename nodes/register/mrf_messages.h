// Min-sum messages of a pairwise MRF (the min-convolution of a cost vector with an edge's table): the inner
// loop that TRW-S and the tree DP share.
#pragma once
#include <algorithm>
#include <vector>

#include "nodes/register/mrf.h"

namespace mf::nodes::registration {

/// Prepares an MRF's pairwise model for message passing: tables and their transposes padded to stride(),
/// label vectors as columns. Holds a reference to `mrf`, which must be valid and outlive the kernel. Its
/// methods are const and may be called from several threads at once.
class MessageKernel {
 public:
  explicit MessageKernel(const Mrf& mrf);

  int num_labels() const { return num_labels_; }
  /// Floats per message buffer: num_labels rounded up to a multiple of 8, so the inner loops have no tail.
  int stride() const { return stride_; }

  /// out[b] = min_a h[a] + theta_e(a, b), with a the label of endpoint `from` (0 or 1) of edge e and b the
  /// label of its other endpoint. Reads h[0, L); writes out[0, stride()), +infinity past L.
  void send(int edge, int from, const float* h, float* out) const;

  /// acc[b] += theta_e(a, b) for b in [0, L), with a the label of endpoint `from` of edge e.
  void add_costs(int edge, int from, int a, float* acc) const;

 private:
  const Mrf& mrf_;
  int num_labels_ = 0;
  int stride_ = 0;
  const TablePairwise* table_ = nullptr;
  const DisplacementPairwise* displacement_ = nullptr;
  // Table model: per kind, L rows [a][b] then L rows [b][a]; squared-L2 displacement model: L rows of
  // |d_a - d_b|^2. Each row stride() long.
  std::vector<float> rows_;
  std::vector<float> columns_;  // displacement model: d_x, d_y, d_z of every label, each stride() long
};

/// min(v[0], ..., v[stride - 1]) for a stride that is a multiple of 8 (pad with +infinity). Eight running
/// minima, because a single one is a serial chain the compiler may not vectorise without -ffast-math.
inline float min_of(const float* v, int stride) {
  float m[8];
  std::copy(v, v + 8, m);
  for (int b = 8; b < stride; b += 8)
    for (int k = 0; k < 8; ++k) m[k] = std::min(m[k], v[b + k]);
  return *std::min_element(m, m + 8);
}

}  // namespace mf::nodes::registration
