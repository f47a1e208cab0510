#include "framework/registry.h"

#include <algorithm>
#include <fstream>
#include <random>
#include <unistd.h>

#include "framework/allocation_error.h"
#include "framework/error.h"
#include "framework/memory_limit.h"
#include "framework/packed.h"

namespace mf {

void Registry::add_type(TypeInfo info) {
  auto name = info.name;
  types_[name] = std::move(info);
}

void Registry::add(NodeType type) {
  if (nodes_.count(type.id))
    throw Error("node type '" + type.id + "' is registered twice", "give the plugin's node a different id");
  for (const auto& ports : {type.inputs, type.outputs})
    for (const auto& p : ports)
      if (!types_.count(p.type))
        throw Error("node type '" + type.id + "' port '" + p.name + "' uses unregistered value type '" +
                        p.type + "'",
                    "register the value type before the nodes that use it");
  auto id = type.id;
  nodes_[id] = std::move(type);
}

void Registry::add_reader(FileReader reader) { readers_.push_back(std::move(reader)); }
void Registry::add_writer(FileWriter writer) { writers_.push_back(std::move(writer)); }

const TypeInfo* Registry::find_type(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

const NodeType* Registry::find(const std::string& id) const {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

bool path_has_extension(const std::filesystem::path& path, const std::string& extension) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name.size() > extension.size() && name.compare(name.size() - extension.size(), extension.size(), extension) == 0;
}

std::filesystem::path resolve_path(const std::filesystem::path& path, std::string& error) {
  std::error_code ec;
  auto resolved = std::filesystem::weakly_canonical(path, ec);
  if (!ec) return resolved;
  error = ec.message();
  auto absolute = std::filesystem::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal();
}

namespace {
// The longest extension of the file name that an item (of `type`, when given) declares; 0 if none.
template <class T>
std::size_t match_length(const T& item, const std::string* type, const std::filesystem::path& path) {
  if (type && item.type != *type) return 0;
  std::size_t best = 0;
  for (const auto& ext : item.extensions)
    if (ext.size() > best && path_has_extension(path, ext)) best = ext.size();
  return best;
}

template <class T>
const T* best_match(const std::vector<T>& list, const std::string* type, const std::filesystem::path& path) {
  const T* best = nullptr;
  std::size_t best_len = 0;
  for (const auto& item : list)
    if (auto len = match_length(item, type, path); len > best_len) {
      best = &item;
      best_len = len;
    }
  return best;
}

// Up to kSniffBytes from the start of the file; empty when it cannot be read.
std::string first_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(kSniffBytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(in ? bytes.size() : static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return bytes;
}

bool sniffs(const FileReader& reader, const std::string& bytes) {
  return reader.sniff && !bytes.empty() && reader.sniff(std::span<const char>(bytes.data(), bytes.size()));
}
}  // namespace

const FileReader* Registry::reader_for(const std::string& type, const std::filesystem::path& path) const {
  if (const FileReader* by_name = best_match(readers_, &type, path)) return by_name;
  const std::string bytes = first_bytes(path);
  for (const auto& r : readers_)
    if (r.type == type && sniffs(r, bytes)) return &r;
  return nullptr;
}

std::vector<const FileReader*> Registry::readers_for(const std::filesystem::path& path) const {
  std::size_t best = 0;
  for (const auto& r : readers_) best = std::max(best, match_length(r, nullptr, path));
  std::vector<const FileReader*> out;
  if (best > 0) {
    for (const auto& r : readers_)
      if (match_length(r, nullptr, path) == best) out.push_back(&r);
    return out;
  }
  const std::string bytes = first_bytes(path);
  for (const auto& r : readers_)
    if (sniffs(r, bytes)) out.push_back(&r);
  return out;
}

const FileWriter* Registry::writer_for(const std::string& type, const std::filesystem::path& path) const {
  return best_match(writers_, &type, path);
}

std::string readable_formats(const Registry& registry, const std::string& type) {
  std::vector<std::string> by_name, by_content;
  auto add = [](std::vector<std::string>& list, const std::string& item) {
    if (std::find(list.begin(), list.end(), item) == list.end()) list.push_back(item);
  };
  for (const auto& r : registry.readers()) {
    if (!type.empty() && r.type != type) continue;
    std::string group;
    for (const auto& e : r.extensions) {
      add(by_name, e);
      group += (group.empty() ? "" : "/") + e;
    }
    if (r.sniff) add(by_content, group);
  }
  auto join = [](const std::vector<std::string>& list, const char* sep) {
    std::string s;
    for (const auto& x : list) s += (s.empty() ? "" : sep) + x;
    return s;
  };
  std::string text = "readable extensions: " + join(by_name, " ");
  if (!by_content.empty()) text += "; recognised by content whatever the name: " + join(by_content, ", ");
  return text;
}

std::string Registry::nearest(const std::string& name, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = std::max<std::size_t>(3, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    auto d = distance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

void write_atomically(const std::filesystem::path& path, const std::string& extension,
                      const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  static thread_local std::mt19937_64 rng(std::random_device{}());
  auto tmp = path.parent_path() /
             ("." + path.filename().string() + ".tmp" + std::to_string(getpid()) + "_" +
              std::to_string(rng() % 1000000000) + extension);
  try {
    write(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

namespace {

namespace fs = std::filesystem;

// MFVALUE3: magic, type name length and name, PackedInfo, packed value; the sizes come first so that a
// truncated file can say how long it should be. MFVALUE2 (PackedInfo at the end) is still read.
constexpr char kNativeMagic[8] = {'M', 'F', 'V', 'A', 'L', 'U', 'E', '3'};
constexpr char kNativeMagicV2[8] = {'M', 'F', 'V', 'A', 'L', 'U', 'E', '2'};
constexpr std::uint64_t kMaxTypeName = 256;

bool is_native(std::span<const char> bytes) {
  if (bytes.size() < 8) return false;
  const std::string_view magic(bytes.data(), 8);
  return magic == std::string_view(kNativeMagic, 8) || magic == std::string_view(kNativeMagicV2, 8);
}

ValuePtr read_native(const Registry& registry, const std::string& type, const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'", "check that the file exists");
  auto bad = [&](const std::string& why) {
    return Error("'" + path.string() + "' is not a readable morphflow .mfv file: " + why, "write it again with morphflow");
  };
  std::error_code ec;
  const std::uint64_t size = fs::file_size(path, ec);
  auto truncated = [&](std::uint64_t expected, bool at_least) {
    return Error("'" + path.string() + "' is truncated or damaged: expected " + (at_least ? "at least " : "") +
                     std::to_string(expected) + " bytes, found " + std::to_string(size),
                 "the file was cut short (an interrupted write, copy or download): write or copy it again");
  };
  char magic[8] = {};
  in.read(magic, 8);
  const bool v2 = in && std::string_view(magic, 8) == std::string_view(kNativeMagicV2, 8);
  if (!in || (!v2 && std::string_view(magic, 8) != std::string_view(kNativeMagic, 8))) throw bad("bad magic");
  std::uint64_t name_len = 0;
  in.read(reinterpret_cast<char*>(&name_len), 8);
  if (!in) throw truncated(16, true);
  if (name_len > kMaxTypeName) throw bad("bad header");
  std::string stored(name_len, '\0');
  in.read(stored.data(), static_cast<std::streamsize>(name_len));
  // Everything but the packed bytes, in either layout.
  const std::uint64_t fixed = 16 + name_len + sizeof(PackedInfo);
  PackedInfo info;
  if (!v2) in.read(reinterpret_cast<char*>(&info), sizeof info);
  if (!in || ec || size < fixed) throw truncated(fixed, true);
  if (v2) {
    const auto start = in.tellg();
    in.seekg(-static_cast<std::streamoff>(sizeof info), std::ios::end);
    in.read(reinterpret_cast<char*>(&info), sizeof info);
    in.seekg(start);
  }
  // Checked before the type, so that a damaged file does not pass for a value of another type.
  std::uint64_t expected = 0;
  if (__builtin_add_overflow(fixed, info.packed_size, &expected) || expected != size) {
    if (v2) throw bad("truncated or damaged (its " + std::to_string(size) + " bytes do not match its trailer)");
    throw truncated(expected, false);
  }
  if (stored != type)
    throw TypeMismatch("'" + path.string() + "' holds a value of type " + stored + ", not " + type,
                       "connect it to an input of type " + stored);
  require_memory(info.raw_size, "'" + path.string() + "' (decoded " + type + ")");
  try {
    return read_packed(in, info, registry.find_type(type)->decode);
  } catch (const std::exception& e) {
    if (allocation_error(e, {}, AllocationSite::File)) throw;  // the caller names the file and the fix
    throw bad(e.what());
  }
}

void write_native(const std::string& type, const Value& value, const fs::path& path) {
  write_atomically(path, ".mfv", [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(kNativeMagic, 8);
    std::uint64_t name_len = type.size();
    out.write(reinterpret_cast<const char*>(&name_len), 8);
    out.write(type.data(), static_cast<std::streamsize>(type.size()));
    const auto info_at = out.tellp();
    PackedInfo info;
    out.write(reinterpret_cast<const char*>(&info), sizeof info);  // placeholder until the sizes are known
    info = write_packed(value, out);
    out.seekp(info_at);
    out.write(reinterpret_cast<const char*>(&info), sizeof info);
    out.close();
    if (!out) throw Error("cannot write '" + path.string() + "'", "check the disk space and permissions");
  });
}

}  // namespace

void add_native_format(Registry& registry, const std::string& type) {
  registry.add_reader({type, {".mfv"},
                       [&registry, type](const fs::path& path, const ReadOptions&, const Context&) {
                         return read_native(registry, type, path);
                       },
                       &is_native});
  registry.add_writer({type, {".mfv"}, [type](const Value& value, const fs::path& path, const Context&) {
                         write_native(type, value, path);
                       }});
}

}  // namespace mf
