#include "nodes/io/vtk_xml_block.h"

#include <algorithm>
#include <string>

namespace mf::nodes::io {

using u64 = std::uint64_t;

u64 BlockReader::left() const {
  const u64 rest = end_ - next_ + (buffer_.size() - used_);
  return (base64_ ? rest / 4 * 3 + 2 : rest) + (pending_.size() - taken_);
}

bool BlockReader::read(unsigned char* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!base64_) {
      if (!next_byte(out[i])) return false;
      continue;
    }
    if (taken_ == pending_.size() && !decode_quantum()) return false;
    out[i] = pending_[taken_++];
  }
  return true;
}

bool BlockReader::next_byte(unsigned char& c) {
  if (used_ == buffer_.size()) {
    if (next_ >= end_) return false;
    buffer_.resize(static_cast<std::size_t>(std::min<u64>(end_ - next_, 1 << 16)));
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(next_));
    in_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
    if (static_cast<std::size_t>(in_.gcount()) != buffer_.size()) return false;
    next_ += buffer_.size();
    used_ = 0;
  }
  c = buffer_[used_++];
  return true;
}

bool BlockReader::decode_quantum() {
  static const std::string kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  unsigned value = 0;
  int bits = 0;
  for (int i = 0; i < 4; ++i) {
    unsigned char c;
    do
      if (!next_byte(c)) return false;
    while (c == ' ' || c == '\t' || c == '\n' || c == '\r');
    if (c == '=') continue;
    const auto at = kAlphabet.find(static_cast<char>(c));
    if (at == std::string::npos) return false;
    value = value << 6 | static_cast<unsigned>(at);
    bits += 6;
  }
  value <<= 24 - bits;
  pending_.clear(), taken_ = 0;
  for (int i = 0; i < bits / 8; ++i) pending_.push_back(static_cast<unsigned char>(value >> (16 - 8 * i)));
  return bits >= 8;
}

}  // namespace mf::nodes::io
