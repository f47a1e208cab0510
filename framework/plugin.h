// Loading out-of-tree node libraries. A plugin exports two C functions:
//   int morphflow_plugin_abi(void);                 // must return mf::kPluginAbi
//   void morphflow_register_plugin(mf::Registry*);   // adds its types, formats and nodes
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace mf {

class Registry;

/// Bumped whenever Registry, NodeType, Value or Context change in a way that breaks compiled plugins.
inline constexpr int kPluginAbi = 2;  // 2: NodeType::check is told which params are known

/// Loads one plugin; throws mf::Error naming the file and the problem (missing, not a plugin, wrong ABI).
void load_plugin(Registry& registry, const std::filesystem::path& path);
/// Loads each path in $MORPHFLOW_PLUGIN_PATH (colon-separated files or folders of .so files).
void load_plugins_from_env(Registry& registry);

}  // namespace mf

#define MORPHFLOW_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))
