#include "framework/cache.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <streambuf>
#include <sys/stat.h>
#include <unistd.h>
#include "framework/packed.h"

#include "framework/error.h"

namespace mf {

namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'M', 'F', 'C', 'A', 'C', 'H', 'E', '1'};

// An open entry file: readers work on the descriptor, so a concurrent writer that renames a new file
// into place mid-read cannot mix two files (size from one, bytes from the other).
struct EntryFile {
  int fd = -1;
  struct stat st {};
  explicit EntryFile(const fs::path& path) {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0 && ::fstat(fd, &st) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ~EntryFile() {
    if (fd >= 0) ::close(fd);
  }
  EntryFile(const EntryFile&) = delete;
  EntryFile& operator=(const EntryFile&) = delete;
  explicit operator bool() const { return fd >= 0; }
};

std::string read_bytes(int fd, std::uint64_t offset, std::uint64_t size) {
  std::string buf(size, '\0');
  std::uint64_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd, buf.data() + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("short read");
    done += static_cast<std::uint64_t>(n);
  }
  return buf;
}

// A read-only stream over a descriptor (from `offset`), for read_packed.
class FdStreamBuf final : public std::streambuf {
 public:
  FdStreamBuf(int fd, std::uint64_t offset) : fd_(fd), pos_(offset), buf_(1 << 16) {}

 protected:
  int_type underflow() override {
    ssize_t n;
    do n = ::pread(fd_, buf_.data(), buf_.size(), static_cast<off_t>(pos_));
    while (n < 0 && errno == EINTR);
    if (n <= 0) return traits_type::eof();
    pos_ += static_cast<std::uint64_t>(n);
    setg(buf_.data(), buf_.data(), buf_.data() + n);
    return traits_type::to_int_type(buf_[0]);
  }

 private:
  int fd_;
  std::uint64_t pos_;
  std::vector<char> buf_;
};

// Removes a damaged entry only if the path still names the file found damaged: a writer may have
// renamed a good one into place since, and that one must stay.
void remove_if_same(const fs::path& path, const struct stat& damaged) {
  struct stat now {};
  if (::stat(path.c_str(), &now) == 0 && now.st_ino == damaged.st_ino && now.st_dev == damaged.st_dev) {
    std::error_code ec;
    fs::remove(path, ec);
  }
}

std::string encode_header(const CacheEntry& e) {
  ByteWriter w;
  w.put_str(e.node_type);
  w.put<std::int32_t>(e.node_version);
  w.put<std::uint64_t>(e.outputs.size());
  for (const auto& o : e.outputs) {
    w.put_str(o.name);
    w.put_str(o.type);
    w.put(o.digest.hi);
    w.put(o.digest.lo);
    w.put(o.offset);
    w.put(o.packed_size);
    w.put(o.raw_size);
    w.put(o.checksum);
    w.put<std::uint64_t>(o.numbers.size());
    for (const auto& n : o.numbers) {
      w.put_str(n.name);
      w.put(n.value);
      w.put_str(n.unit);
    }
    w.put_str(o.summary);
  }
  return w.buffer();
}

// Reads and checks the header: magic, header checksum, and that the file is as long as it says.
std::optional<CacheEntry> read_header(const EntryFile& file, const fs::path& path, std::string& problem) {
  const auto size = static_cast<std::uint64_t>(file.st.st_size);
  try {
    if (size < 16) {
      problem = "truncated header";
      return std::nullopt;
    }
    auto head = read_bytes(file.fd, 0, 8 + 8);
    if (head.compare(0, 8, kMagic, 8) != 0) {
      problem = "bad magic";
      return std::nullopt;
    }
    std::uint64_t header_len;
    std::memcpy(&header_len, head.data() + 8, 8);
    if (header_len > size || 16 + header_len + 8 > size) {
      problem = "truncated header";
      return std::nullopt;
    }
    auto header = read_bytes(file.fd, 16, header_len + 8);
    std::uint64_t sum;
    std::memcpy(&sum, header.data() + header_len, 8);
    if (checksum64(header.data(), header_len) != sum) {
      problem = "header checksum mismatch";
      return std::nullopt;
    }
    ByteReader r(std::string_view(header.data(), header_len));
    CacheEntry e;
    e.node_type = r.get_str();
    e.node_version = r.get<std::int32_t>();
    // Counts are bounded by the header's own length before anything is sized by them (a damaged header
    // must read as corrupt, not as std::length_error).
    auto count = [&] {
      const auto n = r.get<std::uint64_t>();
      if (n > header_len) throw std::runtime_error("encoded value is truncated");
      return n;
    };
    e.outputs.resize(count());
    std::uint64_t end = 16 + header_len + 8;
    for (auto& o : e.outputs) {
      o.name = r.get_str();
      o.type = r.get_str();
      o.digest.hi = r.get<std::uint64_t>();
      o.digest.lo = r.get<std::uint64_t>();
      o.offset = r.get<std::uint64_t>();
      o.packed_size = r.get<std::uint64_t>();
      o.raw_size = r.get<std::uint64_t>();
      o.checksum = r.get<std::uint64_t>();
      o.numbers.resize(count());
      for (auto& n : o.numbers) {
        n.name = r.get_str();
        n.value = r.get<double>();
        n.unit = r.get_str();
      }
      o.summary = r.get_str();
      end = std::max(end, o.offset + o.packed_size);
    }
    if (end != size) {
      problem = "file is " + std::to_string(size) + " bytes, header says " + std::to_string(end);
      return std::nullopt;
    }
    e.file_size = size;
    e.key = Digest::from_hex(path.stem().string());
    e.inode = static_cast<std::uint64_t>(file.st.st_ino);
    std::error_code ec;
    e.used = fs::last_write_time(path, ec);
    return e;
  } catch (const std::exception& ex) {
    problem = ex.what();
    return std::nullopt;
  }
}
}  // namespace

fs::path default_cache_dir() {
  if (const char* env = std::getenv("MORPHFLOW_CACHE"); env && *env) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "morphflow";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "morphflow";
  return fs::temp_directory_path() / "morphflow-cache";
}

Cache::Cache(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_ / "objects", ec);
  if (ec) throw Error("cannot create the cache folder " + (root_ / "objects").string() + ": " + ec.message(),
                      "pass --cache DIR with a writable folder, or set MORPHFLOW_CACHE");
}

fs::path Cache::entry_path(const Digest& key) const {
  auto hex = key.hex();
  return root_ / "objects" / hex.substr(0, 2) / (hex + ".mfc");
}

std::optional<CacheEntry> Cache::lookup(const Digest& key, std::string* problem) const {
  auto path = entry_path(key);
  EntryFile file(path);
  if (!file) return std::nullopt;
  std::string why;
  auto e = read_header(file, path, why);
  if (!e) {
    if (!why.empty()) {
      remove_if_same(path, file.st);
      if (problem) *problem = "corrupt cache entry " + key.hex() + " (" + why + ") was removed";
    }
    return std::nullopt;
  }
  e->key = key;
  std::error_code ec;
  fs::last_write_time(path, fs::file_time_type::clock::now(), ec);  // LRU for gc; harmless if it races
  return e;
}

ValuePtr Cache::load(const Registry& registry, const CacheEntry& entry, std::size_t index) const {
  const auto& o = entry.outputs.at(index);
  auto path = entry_path(entry.key);
  EntryFile file(path);
  auto fail = [&](const std::string& why) -> ValuePtr {
    if (file) remove_if_same(path, file.st);
    throw CorruptEntry("corrupt cache entry " + entry.key.hex() + " (" + entry.node_type + ", output '" + o.name +
                       "'): " + why + "; the entry was removed");
  };
  const TypeInfo* type = registry.find_type(o.type);
  if (!type) return fail("value type '" + o.type + "' is not registered (a plugin missing?)");
  if (!file) return fail("cannot open the file");
  // Another process stored the same key since the lookup (renamed over it): read that file's layout.
  CacheEntry::Output where = o;
  if (entry.inode != 0 && static_cast<std::uint64_t>(file.st.st_ino) != entry.inode) {
    std::string why;
    auto now = read_header(file, path, why);
    if (!now) return fail(why);
    if (index >= now->outputs.size() || now->outputs[index].name != o.name || now->outputs[index].type != o.type)
      return fail("it was replaced by an entry with other outputs");
    where = now->outputs[index];
  }
  FdStreamBuf buf(file.fd, where.offset);
  std::istream in(&buf);
  try {
    return read_packed(in, {where.raw_size, where.packed_size, where.checksum}, type->decode);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

CacheEntry Cache::store(const Digest& key, const std::string& node_type, int node_version,
                        const std::vector<std::string>& names, const std::vector<ValuePtr>& values,
                        const std::vector<Digest>& digests) const {
  CacheEntry e;
  e.key = key;
  e.node_type = node_type;
  e.node_version = node_version;
  for (std::size_t i = 0; i < values.size(); ++i) {
    CacheEntry::Output o;
    o.name = names[i];
    o.type = std::string(values[i]->type_name());
    o.digest = digests[i];
    o.numbers = values[i]->numbers();
    o.summary = values[i]->summary();
    e.outputs.push_back(o);
  }
  // The header's length does not depend on the offsets, sizes and checksums (fixed width), so a
  // placeholder is written first and overwritten once the payloads have been streamed.
  const std::uint64_t header_len = encode_header(e).size();
  auto path = entry_path(key);
  write_atomically(path, ".mfc", [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out)
      throw Error("cannot create cache entry " + path.string() + ": " + std::strerror(errno),
                  "check the free disk space and the permissions of the cache folder");
    out.write(kMagic, 8);
    out.write(reinterpret_cast<const char*>(&header_len), 8);
    out.write(std::string(header_len + 8, '\0').data(), static_cast<std::streamsize>(header_len + 8));
    std::uint64_t offset = 16 + header_len + 8;
    for (std::size_t i = 0; i < values.size(); ++i) {
      PackedInfo info = write_packed(*values[i], out);
      auto& o = e.outputs[i];
      o.offset = offset;
      o.packed_size = info.packed_size;
      o.raw_size = info.raw_size;
      o.checksum = info.checksum;
      offset += info.packed_size;
    }
    std::string header = encode_header(e);
    std::uint64_t sum = checksum64(header.data(), header.size());
    out.seekp(16);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(&sum), 8);
    out.close();
    if (!out) throw Error("cannot write cache entry " + path.string(), "check the free disk space of the cache folder");
    e.file_size = offset;
  });
  return e;
}

std::vector<CacheEntry> Cache::list() const {
  std::vector<CacheEntry> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root_ / "objects", ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (!it->is_regular_file() || it->path().extension() != ".mfc" || it->path().filename().string()[0] == '.') continue;
    std::string why;
    EntryFile file(it->path());
    if (!file) continue;
    if (auto e = read_header(file, it->path(), why)) out.push_back(*e);
  }
  return out;
}

std::vector<std::string> Cache::verify(const Registry& registry) const {
  std::vector<std::string> bad;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root_ / "objects", ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (!it->is_regular_file() || it->path().extension() != ".mfc" || it->path().filename().string()[0] == '.') continue;
    std::string why;
    EntryFile file(it->path());
    if (!file) continue;  // removed or replaced meanwhile
    auto e = read_header(file, it->path(), why);
    if (!e) {
      bad.push_back(it->path().stem().string() + ": " + why);
      remove_if_same(it->path(), file.st);
      continue;
    }
    // An entry of a type this registry lacks (a plugin not loaded) cannot be checked: keep it.
    if (std::any_of(e->outputs.begin(), e->outputs.end(), [&](const CacheEntry::Output& o) { return !registry.find_type(o.type); }))
      continue;
    try {
      for (std::size_t i = 0; i < e->outputs.size(); ++i) load(registry, *e, i);
    } catch (const CorruptEntry& c) {
      bad.push_back(c.what());
    }
  }
  return bad;
}

std::uint64_t Cache::gc(std::uint64_t max_bytes) const {
  std::uint64_t freed = 0;
  // Temporaries of writers that died mid-write (kill -9, power loss): nobody renames them any more.
  std::error_code ec;
  const auto stale = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (auto it = fs::recursive_directory_iterator(root_, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const auto name = it->path().filename().string();
    if (it->is_regular_file() && name[0] == '.' && name.find(".tmp") != std::string::npos && it->last_write_time() < stale) {
      auto size = it->file_size();
      if (fs::remove(it->path(), ec)) freed += size;
    }
  }
  auto entries = list();
  std::sort(entries.begin(), entries.end(), [](const CacheEntry& a, const CacheEntry& b) { return a.used > b.used; });
  std::uint64_t total = 0;
  for (const auto& e : entries) {
    total += e.file_size;
    if (total > max_bytes) {
      if (fs::remove(entry_path(e.key), ec)) freed += e.file_size;
    }
  }
  return freed;
}

void Cache::clear() const {
  std::error_code ec;
  fs::remove_all(root_ / "objects", ec);
  fs::remove_all(runs_dir(), ec);
  fs::remove_all(inputs_dir(), ec);
  fs::create_directories(root_ / "objects", ec);
}

std::optional<std::uint64_t> parse_size(const std::string& text) {
  if (text.empty()) return std::nullopt;
  std::size_t pos = 0;
  double v;
  try {
    v = std::stod(text, &pos);
  } catch (...) {
    return std::nullopt;
  }
  std::string unit = text.substr(pos);
  double mult = 1;
  if (unit == "" || unit == "B") mult = 1;
  else if (unit == "K" || unit == "KB" || unit == "KiB") mult = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MiB") mult = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GiB") mult = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TiB") mult = 1024.0 * 1024 * 1024 * 1024;
  else return std::nullopt;
  if (v < 0) return std::nullopt;
  return static_cast<std::uint64_t>(v * mult);
}

std::string format_size(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) {
    v /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

}  // namespace mf
