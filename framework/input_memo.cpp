// Graph input files are hashed by decoded content; a memo keyed on (path, size, mtime_ns, inode, type,
// reader options) lets an unchanged large file skip being read again.
#include <fstream>
#include <sys/stat.h>

#include "framework/registry.h"
#include "framework/run.h"

namespace mf {

Digest input_digest(const Registry& registry, const Cache& cache, const InputSlot& input, ValuePtr* value,
                    const Context& ctx) {
  struct stat st {};
  if (::stat(input.path.c_str(), &st) != 0)
    throw Error("cannot read input '" + input.name + "': " + input.path.string() + " does not exist", "check the path");
  Hasher id;
  id.str(input.path.string()).str(input.type);
  for (const auto& [k, v] : input.options) id.str(k).str(v);
  const auto memo_path = cache.inputs_dir() / (id.finish().hex() + ".memo");
  const std::string stamp = std::to_string(st.st_size) + " " +
                            std::to_string(static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec) +
                            " " + std::to_string(st.st_ino);
  {
    std::ifstream in(memo_path);
    std::string line;
    if (std::getline(in, line) && line.size() > 33 && line.compare(33, std::string::npos, stamp) == 0) {
      auto d = Digest::from_hex(line.substr(0, 32));
      if (!d.empty()) return d;
    }
  }
  const FileReader* reader = registry.reader_for(input.type, input.path);
  if (!reader) throw Error("no reader for " + input.type + " file " + input.path.string());
  ValuePtr v = reader->read(input.path, input.options, ctx);
  Digest d = v->digest();
  std::error_code ec;
  std::filesystem::create_directories(cache.inputs_dir(), ec);
  try {
    write_atomically(memo_path, ".memo", [&](const std::filesystem::path& tmp) {
      std::ofstream out(tmp);
      out << d.hex() << " " << stamp << "\n";
    });
  } catch (const std::exception&) {
    // a read-only cache only loses the memo, not correctness
  }
  if (value) *value = std::move(v);
  return d;
}

}  // namespace mf
