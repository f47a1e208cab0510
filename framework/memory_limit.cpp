#include "framework/memory_limit.h"

#include <atomic>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/error.h"

namespace mf {

namespace {

std::atomic<std::uint64_t> g_max_memory{0};

// MemAvailable from /proc/meminfo (what the kernel can give without swapping), else the physical memory.
std::uint64_t available_memory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) : UINT64_MAX;
}

}  // namespace

std::uint64_t max_memory() {
  const auto set = g_max_memory.load();
  return set ? set : available_memory();
}

void set_max_memory(std::uint64_t bytes) { g_max_memory = bytes; }

std::optional<std::uint64_t> checked_product(std::initializer_list<std::uint64_t> factors) {
  std::uint64_t p = 1;
  for (auto f : factors)
    if (__builtin_mul_overflow(p, f, &p)) return std::nullopt;
  return p;
}

void require_memory(std::optional<std::uint64_t> bytes, const std::string& what) {
  const auto limit = max_memory();
  if (bytes && *bytes <= limit) return;
  const std::string asked = bytes ? format_size(*bytes) : "more than 16 EiB";
  throw Error(what + " needs " + asked + " of memory, more than the limit of " + format_size(limit),
              "the file is probably damaged or not what its name says; if it is real, raise the limit with "
              "--max-memory SIZE (e.g. --max-memory 64G)");
}

}  // namespace mf
