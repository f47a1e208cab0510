// Registers the domain value types with the framework, as a plugin's types would be.
#pragma once

namespace mf {
class Registry;
/// Adds image, field, transform, mesh, surface, scalars and table, each with the native .mfv format.
void register_types(Registry& registry);
}  // namespace mf
