// For tests that run graphs through the framework with every built-in node and format: one registry for
// the whole test binary, writing a value by extension, and a node's status in a run report.
#pragma once
#include <filesystem>
#include <string>

#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/register_all.h"

namespace mf::test {

inline const Registry& builtin_registry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // lives for the whole run (its readers refer to it)
    register_builtin(*reg);
    return reg;
  }();
  return *r;
}

inline void write_value(const Value& value, const std::filesystem::path& path) {
  builtin_registry().writer_for(std::string(value.type_name()), path)->write(value, path);
}

/// "ran", "cached", ... or "absent" when the report has no node `id`.
inline std::string status_of(const RunReport& report, const std::string& id) {
  for (const auto& n : report.nodes)
    if (n.id == id) return status_name(n.status);
  return "absent";
}

}  // namespace mf::test
