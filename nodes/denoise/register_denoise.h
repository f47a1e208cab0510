// MR denoising nodes (thesis chapter 3) and their rivals.
#pragma once

namespace mf {
class Registry;
/// Registers denoise.*.
void register_denoise_nodes(Registry& registry);
}  // namespace mf
