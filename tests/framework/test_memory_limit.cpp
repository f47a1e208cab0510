#include <catch2/catch.hpp>

#include "framework/error.h"
#include "framework/memory_limit.h"

TEST_CASE("checked_product detects 64-bit overflow") {
  CHECK(mf::checked_product({2, 3, 4}) == std::uint64_t{24});
  CHECK(mf::checked_product({std::uint64_t{1} << 21, std::uint64_t{1} << 21, std::uint64_t{1} << 21}) ==
        std::uint64_t{1} << 63);
  CHECK_FALSE(mf::checked_product({std::uint64_t{1} << 21, std::uint64_t{1} << 21, std::uint64_t{1} << 21, 4}));
}

TEST_CASE("require_memory names who asks, the size and the limit") {
  mf::set_max_memory(1024 * 1024);
  CHECK_NOTHROW(mf::require_memory(1024 * 1024, "x"));
  try {
    mf::require_memory(std::uint64_t{3} << 30, "'a.nii' (header: 1024 x 1024 x 768 voxels of 4 bytes)");
    FAIL("no error");
  } catch (const mf::Error& e) {
    CHECK(std::string(e.what()) ==
          "'a.nii' (header: 1024 x 1024 x 768 voxels of 4 bytes) needs 3.0 GiB of memory, more than the limit of 1.0 MiB");
    CHECK(std::string(e.help()).find("--max-memory") != std::string::npos);
  }
  CHECK_THROWS_AS(mf::require_memory(std::nullopt, "x"), mf::Error);
  mf::set_max_memory(0);
  CHECK(mf::max_memory() > 1024 * 1024);
}
