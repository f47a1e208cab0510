// Binary encoding of values for the cache: a growable writer and a bounds-checked reader.
#pragma once
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mf {

/// Appends trivially copyable fields and length-prefixed arrays to a byte string (host byte order:
/// cache entries are not meant to move between machines of different endianness).
class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_str(std::string_view s) {
    put<std::uint64_t>(s.size());
    buf_.append(s.data(), s.size());
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_strs(const std::vector<std::string>& v) {
    put<std::uint64_t>(v.size());
    for (const auto& s : v) put_str(s);
  }
  std::string& buffer() { return buf_; }

 private:
  std::string buf_;
};

/// Reads what ByteWriter wrote; throws std::runtime_error on truncation.
class ByteReader {
 public:
  explicit ByteReader(std::string_view data) : data_(data) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  std::string get_str() {
    auto n = get<std::uint64_t>();
    return std::string(take(n), n);
  }
  template <class T>
  std::vector<T> get_vec() {
    auto n = get<std::uint64_t>();
    if (n > data_.size() / (sizeof(T) ? sizeof(T) : 1)) throw std::runtime_error("encoded array is truncated");
    std::vector<T> v(n);
    std::memcpy(v.data(), take(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  std::vector<std::string> get_strs() {
    auto n = get<std::uint64_t>();
    std::vector<std::string> v;
    for (std::uint64_t i = 0; i < n; ++i) v.push_back(get_str());
    return v;
  }
  bool done() const { return pos_ == data_.size(); }

 private:
  const char* take(std::size_t n) {
    if (n > data_.size() - pos_) throw std::runtime_error("encoded value is truncated");
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string_view data_;
  std::size_t pos_ = 0;
};

}  // namespace mf
