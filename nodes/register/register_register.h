// Registers the registration nodes (affine, FFD levels).
#pragma once

namespace mf {
class Registry;
void register_registration_nodes(Registry& registry);
}  // namespace mf
