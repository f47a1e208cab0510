// One file reader under libFuzzer, picked at build time (tests/fuzz/CMakeLists.txt): MF_FUZZ_TYPE is the
// value type asked for and MF_FUZZ_FILES the file names, comma-separated; with two names the input holds
// both files, separated by fuzz::kNextFile, and the reader is given the first.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "framework/error.h"
#include "framework/registry.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::vector<std::string> file_names() {
  std::vector<std::string> names;
  std::string all = MF_FUZZ_FILES;
  for (std::size_t start = 0;;) {
    const auto comma = all.find(',', start);
    names.push_back(all.substr(start, comma - start));
    if (comma == std::string::npos) return names;
    start = comma + 1;
  }
}

const std::vector<std::string>& names() {
  static const auto n = file_names();
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mf::fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = mf::fuzz::split_files({reinterpret_cast<const char*>(data), size}, names().size());
  std::filesystem::path first;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    auto path = mf::fuzz::write_input(names()[i], parts[i]);
    if (i == 0) first = path;
  }
  const mf::FileReader* reader = mf::fuzz::registry().reader_for(MF_FUZZ_TYPE, first);
  if (!reader) __builtin_trap();  // a build mistake: no reader for this type and name
  try {
    reader->read(first, {});
  } catch (const mf::Error&) {
  }
  return 0;
}
