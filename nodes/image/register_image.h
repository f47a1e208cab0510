// Generic image nodes: phantom generation, smoothing, arithmetic, statistics.
#pragma once

namespace mf {
class Registry;
void register_image_nodes(Registry& registry);
}  // namespace mf
