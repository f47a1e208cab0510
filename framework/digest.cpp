#include "framework/digest.h"

#include <cmath>
#include <cstring>
#include <xxhash.h>

namespace mf {

struct Hasher::State {
  XXH3_state_t* s = XXH3_createState();
  ~State() { XXH3_freeState(s); }
};

Hasher::Hasher() : state_(std::make_unique<State>()) { XXH3_128bits_reset(state_->s); }
Hasher::~Hasher() = default;

Hasher& Hasher::bytes(const void* data, std::size_t size) {
  XXH3_128bits_update(state_->s, data, size);
  return *this;
}

Hasher& Hasher::u64(std::uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));  // little-endian on every host
  return bytes(b, 8);
}

Hasher& Hasher::f64(double v) {
  if (v == 0.0) v = 0.0;
  if (std::isnan(v)) v = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t bits;
  std::memcpy(&bits, &v, 8);
  return u64(bits);
}

Hasher& Hasher::str(std::string_view s) {
  u64(s.size());
  return bytes(s.data(), s.size());
}

Digest Hasher::finish() const {
  XXH128_hash_t h = XXH3_128bits_digest(state_->s);
  Digest d{h.high64, h.low64};
  if (d.empty()) d.lo = 1;  // keep zero reserved for "no value"
  return d;
}

Digest digest_of(const void* data, std::size_t size) {
  XXH128_hash_t h = XXH3_128bits(data, size);
  return {h.high64, h.low64};
}

std::uint64_t checksum64(const void* data, std::size_t size) { return XXH3_64bits(data, size); }

Checksum::Checksum() : state_(XXH3_createState()) { XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_)); }
Checksum::~Checksum() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }
void Checksum::update(const void* data, std::size_t size) { XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, size); }
std::uint64_t Checksum::value() const { return XXH3_64bits_digest(static_cast<XXH3_state_t*>(state_)); }

std::string Digest::hex() const {
  static const char* kDigits = "0123456789abcdef";
  std::string out(32, '0');
  for (int i = 0; i < 16; ++i) {
    out[15 - i] = kDigits[(hi >> (4 * i)) & 15];
    out[31 - i] = kDigits[(lo >> (4 * i)) & 15];
  }
  return out;
}

Digest Digest::from_hex(std::string_view text) {
  if (text.size() != 32) return {};
  Digest d;
  for (int i = 0; i < 32; ++i) {
    char c = text[i];
    int v = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (v < 0) return {};
    std::uint64_t& part = i < 16 ? d.hi : d.lo;
    part = (part << 4) | static_cast<std::uint64_t>(v);
  }
  return d;
}

}  // namespace mf
