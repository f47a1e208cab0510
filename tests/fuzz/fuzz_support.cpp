#include "tests/fuzz/fuzz_support.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <unistd.h>

#include "framework/memory_limit.h"
#include "framework/registry.h"
#include "nodes/register_all.h"

namespace mf::fuzz {

namespace fs = std::filesystem;

namespace {

fs::path scratch_base() {
  if (const char* tmp = std::getenv("TMPDIR"); tmp && *tmp) return tmp;
  std::error_code ec;
  if (fs::is_directory("/dev/shm", ec) && access("/dev/shm", W_OK) == 0) return "/dev/shm";
  return "/tmp";
}

const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = scratch_base() / ("morphflow_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

}  // namespace

void init() {
  set_max_memory(kMaxMemory);
  scratch();
  registry();
}

const Registry& registry() {
  static const auto reg = [] {
    auto r = std::make_unique<Registry>();
    register_builtin(*r);
    return r;
  }();
  return *reg;
}

fs::path write_input(const std::string& name, std::string_view bytes) {
  const fs::path path = scratch() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    // Not the reader's fault: stop rather than fuzz with a half-written file.
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

std::vector<std::string_view> split_files(std::string_view data, std::size_t count) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < count) {
    const auto at = data.find(kNextFile);
    if (at == std::string_view::npos) break;
    parts.push_back(data.substr(0, at));
    data.remove_prefix(at + kNextFile.size());
  }
  parts.push_back(data);
  parts.resize(count);
  return parts;
}

}  // namespace mf::fuzz
