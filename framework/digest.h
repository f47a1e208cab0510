// 128-bit content digests (XXH3-128) and a streaming hasher for value contents and cache keys.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace mf {

/// A 128-bit content digest. Zero means "no value".
struct Digest {
  std::uint64_t hi = 0, lo = 0;
  bool operator==(const Digest&) const = default;
  bool empty() const { return hi == 0 && lo == 0; }
  /// 32 lowercase hex digits.
  std::string hex() const;
  /// Parses 32 hex digits; returns an empty digest on malformed text.
  static Digest from_hex(std::string_view text);
};

/// Streaming XXH3-128. Feed typed fields with their sizes so that adjacent fields cannot alias.
class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  Hasher& bytes(const void* data, std::size_t size);
  Hasher& u64(std::uint64_t v);
  Hasher& i64(std::int64_t v) { return u64(static_cast<std::uint64_t>(v)); }
  /// Canonical double: -0 becomes 0 and every NaN the same pattern, so equal numbers hash equally.
  Hasher& f64(double v);
  /// Length-prefixed string.
  Hasher& str(std::string_view s);
  Hasher& digest(const Digest& d) { return u64(d.hi).u64(d.lo); }
  Digest finish() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// One-shot XXH3-128 of a buffer.
Digest digest_of(const void* data, std::size_t size);
/// One-shot XXH3-64 of a buffer (checksums).
std::uint64_t checksum64(const void* data, std::size_t size);

/// Streaming XXH3-64, for checksums of data that passes through in chunks.
class Checksum {
 public:
  Checksum();
  ~Checksum();
  Checksum(const Checksum&) = delete;
  Checksum& operator=(const Checksum&) = delete;
  void update(const void* data, std::size_t size);
  std::uint64_t value() const;

 private:
  void* state_;
};

}  // namespace mf
