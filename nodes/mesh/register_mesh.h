// Registers the mesh nodes (warp, quality).
#pragma once

namespace mf {
class Registry;
void register_mesh_nodes(Registry& registry);
}  // namespace mf
