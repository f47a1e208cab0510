// The persistent content-addressed cache: one file per node result, written atomically, checksummed.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "framework/digest.h"
#include "framework/registry.h"
#include "framework/value.h"

namespace mf {

/// What a cache entry holds, read from its header without touching the payloads.
struct CacheEntry {
  Digest key;
  std::string node_type;
  int node_version = 0;
  struct Output {
    std::string name, type;
    Digest digest;
    std::uint64_t offset = 0, packed_size = 0, raw_size = 0, checksum = 0;
    std::vector<NamedNumber> numbers;  ///< the value's numbers(), so reports need not load it
    std::string summary;               ///< the value's one-line summary, likewise
  };
  std::vector<Output> outputs;
  std::uint64_t file_size = 0;
  std::uint64_t inode = 0;  ///< of the file the header was read from (a concurrent store may replace it)
  std::filesystem::file_time_type used;  ///< last write or hit (for gc)
};

/// Raised when an entry's payload fails its checksum or does not decode; the entry has been removed.
class CorruptEntry : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The default cache folder: $MORPHFLOW_CACHE, else $XDG_CACHE_HOME/morphflow, else ~/.cache/morphflow.
std::filesystem::path default_cache_dir();

/// Safe under concurrent writers from several processes: entries appear by atomic rename, readers verify.
class Cache {
 public:
  explicit Cache(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  /// The entry's header if present and intact (a truncated or damaged header is removed and reported
  /// through `problem`). Marks the entry as used.
  std::optional<CacheEntry> lookup(const Digest& key, std::string* problem = nullptr) const;
  /// Loads one output, verifying its checksum; throws CorruptEntry (and removes the entry) on damage.
  ValuePtr load(const Registry& registry, const CacheEntry& entry, std::size_t output) const;
  /// Stores a node's outputs under `key` atomically. Returns the header written.
  CacheEntry store(const Digest& key, const std::string& node_type, int node_version,
                   const std::vector<std::string>& names, const std::vector<ValuePtr>& values,
                   const std::vector<Digest>& digests) const;

  /// Every entry (headers only), for ls/du/gc.
  std::vector<CacheEntry> list() const;
  /// Fully reads every entry; removes and returns the keys of damaged ones.
  std::vector<std::string> verify(const Registry& registry) const;
  /// Removes least recently used entries until the total is at most max_bytes. Returns bytes freed.
  std::uint64_t gc(std::uint64_t max_bytes) const;
  void clear() const;

  std::filesystem::path entry_path(const Digest& key) const;
  std::filesystem::path runs_dir() const { return root_ / "runs"; }
  std::filesystem::path inputs_dir() const { return root_ / "inputs"; }

 private:
  std::filesystem::path root_;
};

/// Parses "500M", "2G", "1024" (bytes) etc.
std::optional<std::uint64_t> parse_size(const std::string& text);
std::string format_size(std::uint64_t bytes);

}  // namespace mf
