#include "framework/plugin.h"

#include <cstdlib>
#include <dlfcn.h>
#include <sstream>

#include "framework/error.h"
#include "framework/registry.h"

namespace mf {

namespace fs = std::filesystem;

void load_plugin(Registry& registry, const fs::path& path) {
  if (!fs::exists(path)) throw Error("plugin " + path.string() + " does not exist", "check the --plugin path");
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw Error(std::string("cannot load plugin ") + path.string() + ": " + dlerror(),
                           "build the plugin against this morphflow (same compiler and framework headers)");
  using AbiFn = int (*)();
  using RegisterFn = void (*)(Registry*);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "morphflow_plugin_abi"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, "morphflow_register_plugin"));
  if (!abi || !reg) {
    dlclose(handle);
    throw Error(path.string() + " is not a morphflow plugin (it lacks morphflow_plugin_abi or morphflow_register_plugin)",
                "export both with MORPHFLOW_PLUGIN_EXPORT (see plugins/example)");
  }
  if (int got = abi(); got != kPluginAbi) {
    dlclose(handle);
    throw Error("plugin " + path.string() + " was built for plugin ABI " + std::to_string(got) + ", this morphflow has ABI " +
                    std::to_string(kPluginAbi),
                "rebuild the plugin against this version of morphflow");
  }
  reg(&registry);  // the handle stays open: the registry now holds the plugin's functions
}

void load_plugins_from_env(Registry& registry) {
  const char* env = std::getenv("MORPHFLOW_PLUGIN_PATH");
  if (!env || !*env) return;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (item.empty()) continue;
    if (fs::is_directory(item)) {
      for (const auto& e : fs::directory_iterator(item))
        if (e.path().extension() == ".so") load_plugin(registry, e.path());
    } else {
      load_plugin(registry, item);
    }
  }
}

}  // namespace mf
