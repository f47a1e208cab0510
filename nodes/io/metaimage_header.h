// Reads and checks a MetaImage (.mha, .mhd) text header and finds its voxel data, without MetaIO.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace mf::nodes::io {

/// The element types MetaIO writes (MET_CHAR ... MET_DOUBLE; MET_LONG is 32 bits).
enum class MetaElement { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

/// A checked MetaImage header, in the file's LPS frame. 2D headers are padded to 3D (one slice,
/// identity third axis); of a 4D header, whose 4th size must be 1, the first three axes are kept.
struct MetaImageHeader {
  int ndims = 0;
  std::array<std::int64_t, 3> dims{1, 1, 1};
  std::array<double, 3> spacing{1, 1, 1};
  std::array<double, 3> offset{0, 0, 0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< [3c + r]: axis c's direction, as TransformMatrix lists it
  MetaElement element = MetaElement::Float32;
  int element_bytes = 4;
  std::int64_t channels = 1;          ///< ElementNumberOfChannels, interleaved per voxel
  bool binary = true;                 ///< false: the values are written as text
  bool msb = false;                   ///< big-endian values
  bool compressed = false;            ///< a zlib stream
  std::uint64_t compressed_size = 0;  ///< CompressedDataSize; 0: up to the end of the file
  std::int64_t header_size = 0;       ///< HeaderSize: bytes to skip (> 0), or -1 for "the data ends the file"
  std::string data_file;              ///< ElementDataFile as written
  std::uint64_t header_end = 0;       ///< the byte after the ElementDataFile line (where LOCAL data starts)

  std::uint64_t value_count() const;  ///< voxels times channels
  std::uint64_t data_bytes() const;   ///< the voxel data as stored, uncompressed
};

/// Parses `Key = Value` lines up to ElementDataFile and checks every field morphflow uses (NDims,
/// DimSize, ElementType, ElementNumberOfChannels, spacing, offset, matrix, data flags) before anything
/// is allocated; the volume's size goes through mf::require_memory. A line that is not `Key = Value`,
/// or a value that does not parse, is an error naming file:line. Throws mf::Error.
MetaImageHeader read_metaimage_header(const std::filesystem::path& path);

/// Where a header's voxel data is.
struct MetaImageData {
  std::filesystem::path file;  ///< the header itself for LOCAL data
  std::uint64_t start = 0;     ///< byte offset of the data in `file`
  std::uint64_t size = 0;      ///< bytes from `start` to the end of `file`
};

/// Finds the data file and where the data starts. A file named by the header must stay inside the
/// header's folder, judged on the name as written (lexically: not absolute, no `..` climbing out);
/// symbolic links inside the folder are followed, as git-annex and DataLad keep data behind them.
/// `allow_outside_data` lifts that rule. Multi-file data (LIST, %d patterns) is refused, as is a
/// data file that is not a regular file. Throws mf::Error naming the rule that refused it.
MetaImageData locate_metaimage_data(const MetaImageHeader& header, const std::filesystem::path& header_path,
                                    bool allow_outside_data);

}  // namespace mf::nodes::io
