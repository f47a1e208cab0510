// Shared by the level-1 routine tests: a temporary folder, the registry, and numbers from a run report.
#pragma once
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <unistd.h>

#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/register_all.h"

namespace mf::test {

struct Level1Dir {
  std::filesystem::path root;
  Level1Dir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "morphflow-level1-XXXXXX").string();
    REQUIRE(::mkdtemp(pattern.data()));
    root = pattern;
  }
  ~Level1Dir() {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  }
  std::string operator/(const std::string& rel) const { return (root / rel).string(); }
};

inline const Registry& level1_registry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // lives for the whole run (its native readers refer to it)
    register_builtin(*reg);
    return reg;
  }();
  return *r;
}

/// The number "port.name" of node `id` in a run report; NaN when absent.
inline double report_number(const RunReport& r, const std::string& id, const std::string& name) {
  for (const auto& n : r.nodes)
    if (n.id == id)
      for (const auto& v : n.numbers)
        if (v.name == name) return v.value;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace mf::test
