#include "framework/registry.h"

#include <algorithm>
#include <fstream>
#include <random>
#include <unistd.h>

#include "framework/error.h"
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

namespace {
template <class T>
const T* best_match(const std::vector<T>& list, const std::string* type, const std::filesystem::path& path) {
  const T* best = nullptr;
  std::size_t best_len = 0;
  for (const auto& item : list) {
    if (type && item.type != *type) continue;
    for (const auto& ext : item.extensions)
      if (path_has_extension(path, ext) && ext.size() > best_len) {
        best = &item;
        best_len = ext.size();
      }
  }
  return best;
}
}  // namespace

const FileReader* Registry::reader_for(const std::string& type, const std::filesystem::path& path) const {
  return best_match(readers_, &type, path);
}
const FileWriter* Registry::writer_for(const std::string& type, const std::filesystem::path& path) const {
  return best_match(writers_, &type, path);
}
const FileReader* Registry::any_reader_for(const std::filesystem::path& path) const {
  return best_match(readers_, static_cast<const std::string*>(nullptr), path);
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
constexpr char kNativeMagic[8] = {'M', 'F', 'V', 'A', 'L', 'U', 'E', '2'};
}

// .mfv: magic, type name, then the packed value; sizes and checksum follow it, at the end of the file.
void add_native_format(Registry& registry, const std::string& type) {
  registry.add_reader({type, {".mfv"}, [&registry, type](const std::filesystem::path& path, const ReadOptions&) {
                         std::ifstream in(path, std::ios::binary);
                         if (!in) throw Error("cannot open '" + path.string() + "'", "check that the file exists");
                         auto bad = [&](const std::string& why) {
                           return Error("'" + path.string() + "' is not a readable morphflow .mfv file: " + why,
                                        "write it again with morphflow");
                         };
                         char magic[8] = {};
                         in.read(magic, 8);
                         if (!in || std::string(magic, 8) != std::string(kNativeMagic, 8)) throw bad("bad magic");
                         std::uint64_t name_len = 0;
                         in.read(reinterpret_cast<char*>(&name_len), 8);
                         if (!in || name_len > 256) throw bad("bad header");
                         std::string stored(name_len, '\0');
                         in.read(stored.data(), static_cast<std::streamsize>(name_len));
                         if (stored != type)
                           throw Error("'" + path.string() + "' holds a value of type " + stored + ", not " + type,
                                       "connect it to an input of type " + stored);
                         const auto start = in.tellg();
                         PackedInfo info;
                         in.seekg(-24, std::ios::end);
                         in.read(reinterpret_cast<char*>(&info), 24);
                         if (!in) throw bad("file is truncated");
                         in.seekg(start);
                         try {
                           return read_packed(in, info, registry.find_type(type)->decode);
                         } catch (const std::exception& e) {
                           throw bad(e.what());
                         }
                       }});
  registry.add_writer({type, {".mfv"}, [type](const Value& value, const std::filesystem::path& path) {
                         write_atomically(path, ".mfv", [&](const std::filesystem::path& tmp) {
                           std::ofstream out(tmp, std::ios::binary);
                           out.write(kNativeMagic, 8);
                           std::uint64_t name_len = type.size();
                           out.write(reinterpret_cast<const char*>(&name_len), 8);
                           out.write(type.data(), static_cast<std::streamsize>(type.size()));
                           PackedInfo info = write_packed(value, out);
                           out.write(reinterpret_cast<const char*>(&info), 24);
                           out.close();
                           if (!out) throw Error("cannot write '" + path.string() + "'", "check the disk space and permissions");
                         });
                       }});
}

}  // namespace mf
