// Spatially regularised fuzzy C-means (FCM_S, Ahmed et al. 2002; thesis eq. 3.10) with fuzziness p = 2.
#pragma once
#include <vector>

#include "framework/context.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

struct FcmSettings {
  double nu = 0.7;           ///< neighbourhood factor (alpha of Ahmed et al.)
  int max_iterations = 100;
  double tolerance = 1e-3;   ///< stop when no centre moves more than tolerance * (max - min intensity)
};

struct FcmResult {
  std::vector<double> centres;  ///< ascending
  Image labels;                 ///< class index 0..c-1 (0 = darkest) of the largest membership
  int iterations = 0;
  bool converged = false;
};

/// Minimises sum_ik u_ik^2 (x_k - v_i)^2 + (nu / N_R) sum_ik u_ik^2 sum_{r in N_k} (x_r - v_i)^2 over the 8
/// (2D) or 26 (3D) in-image neighbours N_k. The neighbourhood sum is expanded as N_R (q_k - 2 v_i m_k + v_i^2)
/// with m_k, q_k the neighbour mean and mean square, so an iteration costs O(c) per voxel:
///   u_ik = d_ik^-1 / sum_j d_jk^-1,  d_ik = (x_k - v_i)^2 + nu (q_k - 2 v_i m_k + v_i^2),
///   v_i  = sum_k u_ik^2 (x_k + nu m_k) / ((1 + nu) sum_k u_ik^2)       (Ahmed et al. 2002, eqs. 11, 16).
/// Starts from `initial` (any order). Throws mf::Error on a constant image or fewer distinct intensities than
/// classes. Deterministic for every thread count.
FcmResult fcm_s(const Image& image, const std::vector<double>& initial, const FcmSettings& settings, const Context& ctx);

/// `classes` evenly spaced prototypes between the 0.5 and 99.5 percentiles of the image.
std::vector<double> spread_prototypes(const Image& image, int classes);

/// Number of distinct voxel values, counting at most up to `limit` (so it stops early).
int distinct_values(const std::vector<float>& data, int limit);

}  // namespace mf::nodes::denoise
