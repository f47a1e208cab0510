// Registers every built-in value type, file format and node type.
#pragma once

namespace mf {
class Registry;
/// The full built-in registry content: types first, then formats, then nodes.
void register_builtin(Registry& registry);
}  // namespace mf
