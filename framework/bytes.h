// Binary encoding of values for the cache: a writer and a bounds-checked reader that can stream, so a
// large volume goes between its own memory and the compressor without an intermediate copy.
#pragma once
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mf {

/// Appends trivially copyable fields and length-prefixed arrays (host byte order: cache entries are not
/// meant to move between machines of different endianness). With a sink, bytes are handed over in
/// chunks and large arrays straight from their own memory.
class ByteWriter {
 public:
  using Sink = std::function<void(const char*, std::size_t)>;
  ByteWriter() = default;
  explicit ByteWriter(Sink sink) : sink_(std::move(sink)) {}
  ~ByteWriter() = default;

  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_str(std::string_view s) {
    put<std::uint64_t>(s.size());
    append(s.data(), s.size());
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_strs(const std::vector<std::string>& v) {
    put<std::uint64_t>(v.size());
    for (const auto& s : v) put_str(s);
  }
  /// Without a sink: everything written. With one: what is not yet flushed.
  std::string& buffer() { return buf_; }
  /// Hands any buffered bytes to the sink.
  void flush() {
    if (sink_ && !buf_.empty()) {
      sink_(buf_.data(), buf_.size());
      buf_.clear();
    }
  }
  std::uint64_t bytes_written() const { return total_; }

 private:
  static constexpr std::size_t kChunk = 1 << 20;
  void append(const char* p, std::size_t n) {
    total_ += n;
    if (sink_ && n >= kChunk) {  // large arrays skip the buffer
      flush();
      sink_(p, n);
      return;
    }
    buf_.append(p, n);
    if (sink_ && buf_.size() >= kChunk) flush();
  }
  Sink sink_;
  std::string buf_;
  std::uint64_t total_ = 0;
};

/// Reads what ByteWriter wrote, from memory or from a source that fills a destination buffer
/// (returning the bytes it gave); throws std::runtime_error on truncation.
class ByteReader {
 public:
  using Source = std::function<std::size_t(char*, std::size_t)>;
  explicit ByteReader(std::string_view data) : data_(data), remaining_(data.size()) {}
  /// Streaming: at most `size` bytes will be read from `source`.
  ByteReader(Source source, std::uint64_t size) : source_(std::move(source)), remaining_(size) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    take(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
  }
  std::string get_str() {
    auto n = get<std::uint64_t>();
    check(n);
    std::string s(n, '\0');
    take(s.data(), n);
    return s;
  }
  template <class T>
  std::vector<T> get_vec() {
    auto n = get<std::uint64_t>();
    if (n > remaining_ / (sizeof(T) ? sizeof(T) : 1)) throw std::runtime_error("encoded array is truncated");
    std::vector<T> v(n);
    take(reinterpret_cast<char*>(v.data()), n * sizeof(T));
    return v;
  }
  std::vector<std::string> get_strs() {
    auto n = get<std::uint64_t>();
    check(n);
    std::vector<std::string> v;
    for (std::uint64_t i = 0; i < n; ++i) v.push_back(get_str());
    return v;
  }
  bool done() const { return remaining_ == 0; }

 private:
  void check(std::uint64_t n) const {
    if (n > remaining_) throw std::runtime_error("encoded value is truncated");
  }
  void take(char* out, std::size_t n) {
    check(n);
    if (source_) {
      std::size_t got = 0;
      while (got < n) {
        std::size_t k = source_(out + got, n - got);
        if (k == 0) throw std::runtime_error("encoded value is truncated");
        got += k;
      }
    } else {
      std::memcpy(out, data_.data() + (data_.size() - remaining_), n);
    }
    remaining_ -= n;
  }
  std::string_view data_;
  Source source_;
  std::uint64_t remaining_ = 0;
};

}  // namespace mf
