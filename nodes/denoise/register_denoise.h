// MR denoising nodes (thesis chapter 3), their rivals, the median post-filter and image similarity.
#pragma once

namespace mf {
class Registry;
/// Registers denoise.*, filter.median and eval.image_similarity.
void register_denoise_nodes(Registry& registry);
}  // namespace mf
