// Registers the transform nodes (sampling, Jacobians, composition).
#pragma once

namespace mf {
class Registry;
void register_transform_nodes(Registry& registry);
}  // namespace mf
