// Branch-free float helpers that vectorise without -ffast-math (the per-voxel exp of diffusivities and NLM).
#pragma once
#include <bit>
#include <cstdint>

namespace mf::nodes::denoise {

/// The smallest argument exp_neg handles (exp(-87) ~ 1.6e-38 is still a normal float).
inline constexpr float kExpFloor = -87.0f;

/// Returns v unchanged but hides its value from the optimiser. Used for exp_neg's floor: with a literal
/// floor GCC's jump threading splits the clamp into a constant-result path, and the loop no longer
/// vectorises ("control flow in loop"). Call it once per kernel, not per voxel.
inline float opaque(float v) {
  asm volatile("" : "+m"(v));
  return v;
}

/// exp(x) for x <= 0, clamped below at `floor` (pass opaque(kExpFloor)); relative error below 1e-6 for
/// x > -10 and below 5e-6 down to -87 (the float range reduction x * log2(e) dominates there).
/// Range reduction x = n ln2 + f with |f| <= ln2 / 2 (n by the 1.5 * 2^23 rounding trick, read back from
/// the float's bits), then a degree-6 Taylor polynomial; std::exp does not vectorise.
inline float exp_neg(float x, float floor) {
  x = x > floor ? x : floor;
  const float t = x * 1.44269504088896341f;
  const float r = t + 12582912.0f;
  const float n = r - 12582912.0f;
  const float f = (t - n) * 0.693147180559945309f;
  float p = 1.0f / 720.0f;
  p = p * f + 1.0f / 120.0f;
  p = p * f + 1.0f / 24.0f;
  p = p * f + 1.0f / 6.0f;
  p = p * f + 0.5f;
  p = p * f + 1.0f;
  p = p * f + 1.0f;
  const std::int32_t ni = std::bit_cast<std::int32_t>(r) - 0x4B400000;
  return p * std::bit_cast<float>((ni + 127) << 23);
}

}  // namespace mf::nodes::denoise
