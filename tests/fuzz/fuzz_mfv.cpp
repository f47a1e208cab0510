// The native .mfv value decoder under libFuzzer. The reader is registered per value type and refuses a
// file of another type, so the type is taken from the file's own header (magic, 8-byte name length,
// name) when it names a registered type, else `image`: then every type's decoder is reached.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "framework/error.h"
#include "framework/registry.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::string stored_type(const std::uint8_t* data, std::size_t size) {
  std::uint64_t length = 0;
  if (size < 16) return {};
  std::memcpy(&length, data + 8, 8);
  if (length > size - 16) return {};
  return {reinterpret_cast<const char*>(data + 16), length};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mf::fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = mf::fuzz::write_input("value.mfv", {reinterpret_cast<const char*>(data), size});
  std::string type = stored_type(data, size);
  if (!mf::fuzz::registry().find_type(type)) type = "image";
  const mf::FileReader* reader = mf::fuzz::registry().reader_for(type, path);
  if (!reader) __builtin_trap();  // every registered type has a .mfv reader (add_native_format)
  try {
    reader->read(path, {});
  } catch (const mf::Error&) {
  }
  return 0;
}
