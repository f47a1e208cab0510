// What the libFuzzer targets share: the built-in registry, a scratch folder per process for the inputs
// (readers take paths), and the split of one input into several files.
//
// A target catches mf::Error only (the input was rejected with a message, as it should be). Anything
// else escapes on purpose: an uncaught std::bad_alloc or length_error terminates at its throw site, so
// libFuzzer reports it with the stack that raised it, like a crash or a sanitizer report.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mf {
class Registry;
}

namespace mf::fuzz {

/// The per-allocation ceiling the targets set (mf::set_max_memory), well below libFuzzer's
/// -rss_limit_mb, so a header check trips before a real allocation does.
constexpr std::uint64_t kMaxMemory = 256ull << 20;

/// Between the files of a two-file input (.mhd + .raw, .node + .elem); see tests/fuzz/corpus.
constexpr std::string_view kNextFile = "\n--- next file ---\n";

/// Sets the memory ceiling and creates the scratch folder; call from LLVMFuzzerInitialize.
void init();

/// The built-in registry (types, formats, nodes), made once.
const Registry& registry();

/// Writes `bytes` to `name` in this process's scratch folder ($TMPDIR, else /dev/shm, else /tmp, in a
/// folder named after the pid, removed at exit) and returns its path.
std::filesystem::path write_input(const std::string& name, std::string_view bytes);

/// `data` cut at the first `count - 1` occurrences of kNextFile into `count` parts (missing parts empty).
std::vector<std::string_view> split_files(std::string_view data, std::size_t count);

}  // namespace mf::fuzz
