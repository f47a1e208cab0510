// Values to and from zstd-compressed byte streams, without an intermediate copy of the encoded value.
#pragma once
#include <cstdint>
#include <functional>
#include <iosfwd>

#include "framework/value.h"

namespace mf {

struct PackedInfo {
  std::uint64_t raw_size = 0, packed_size = 0, checksum = 0;  ///< checksum = XXH3-64 of the packed bytes
};

/// Encodes `value` and writes it zstd-compressed to `out` at its current position.
PackedInfo write_packed(const Value& value, std::ostream& out);

/// Reads `info.packed_size` bytes from `in` at its current position and decodes them with `decode`.
/// Throws std::runtime_error naming the problem (checksum mismatch, bad frame, truncation, decode error).
ValuePtr read_packed(std::istream& in, const PackedInfo& info, const std::function<ValuePtr(ByteReader&)>& decode);

}  // namespace mf
