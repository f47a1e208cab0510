// One data block of a VTK XML file (.vtu, .vtp) read from the file piece by piece: raw bytes, or base64
// text decoded as it is read, so a check of a block's header never holds more of the file than it needs.
#pragma once
#include <cstdint>
#include <fstream>
#include <vector>

namespace mf::nodes::io {

class BlockReader {
 public:
  /// The bytes [begin, end) of `in`, base64-decoded (blanks skipped) when `base64`.
  BlockReader(std::ifstream& in, std::uint64_t begin, std::uint64_t end, bool base64)
      : in_(in), next_(begin), end_(end), base64_(base64) {}

  /// At most this many bytes are left.
  std::uint64_t left() const;

  /// The next n bytes; false when the block ends first.
  bool read(unsigned char* out, std::size_t n);

  /// Base64: VTK encodes a compression header apart from its blocks, so the blocks start at a new quantum.
  void restart() { pending_.clear(), taken_ = 0; }

 private:
  bool next_byte(unsigned char& c);
  bool decode_quantum();

  std::ifstream& in_;
  std::uint64_t next_, end_;  // the part of the file not yet buffered
  bool base64_;
  std::vector<unsigned char> buffer_;
  std::size_t used_ = 0;
  std::vector<unsigned char> pending_;  // decoded bytes of the current base64 quantum
  std::size_t taken_ = 0;
};

}  // namespace mf::nodes::io
