// Helpers for the surface reader tests: reading through the registry, the error of a read.
#pragma once
#include <catch2/catch.hpp>

#include <memory>
#include <string>

#include "framework/error.h"
#include "io_test_util.h"
#include "nodes/types/mesh.h"

namespace mf::test {

inline std::shared_ptr<const Surface> read_surface_file(const fs::path& path) {
  const FileReader* reader = io_registry().reader_for("surface", path);
  REQUIRE(reader);
  return std::dynamic_pointer_cast<const Surface>(reader->read(path, {}));
}

/// The error message of reading `path` as a surface, or "no error".
inline std::string surface_error(const fs::path& path) {
  try {
    read_surface_file(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

/// "'path'" (built by appending: GCC 12 warns falsely about "'" + std::string).
inline std::string quoted_path(const fs::path& path) {
  std::string q = "'";
  q += path.string();
  q += "'";
  return q;
}

}  // namespace mf::test
