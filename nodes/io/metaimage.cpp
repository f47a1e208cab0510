#include "nodes/io/metaimage.h"

#include <vtkmetaio/metaImage.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "framework/error.h"
#include "nodes/io/metaimage_header.h"

namespace mf::nodes::io {

namespace {

// ITK's world frame is LPS; ours is RAS: negate x and y.
constexpr double kFlip[3] = {-1.0, -1.0, 1.0};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// MetaIO's orientation letters name where each axis comes from (ITK: "RAI" for the identity in LPS).
std::string orientation_letters(const Grid& grid) {
  std::string out;
  for (int c = 0; c < 3; ++c) {
    int best = 0;
    for (int r = 1; r < 3; ++r)
      if (std::abs(grid.direction[3 * r + c]) > std::abs(grid.direction[3 * best + c])) best = r;
    const double lps = kFlip[best] * grid.direction[3 * best + c];
    const char* letters[3] = {"RL", "AP", "IS"};  // increasing x (LPS) runs from R to L, etc.
    out += lps >= 0 ? letters[best][0] : letters[best][1];
  }
  return out;
}

Error truncated(const std::filesystem::path& file, std::uint64_t have, std::uint64_t expected) {
  return Error("'" + file.string() + "' is truncated: " + std::to_string(have) + " bytes of voxel data, expected " +
                   std::to_string(expected),
               "the file is incomplete; copy or export it again");
}

// Checks the data's length against the header's before anything of that size is allocated.
void check_data_size(const MetaImageHeader& h, const MetaImageData& d) {
  if (!h.binary) return;  // text: only parsing can tell
  if (!h.compressed) {
    if (d.size < h.data_bytes()) throw truncated(d.file, d.size, h.data_bytes());
    return;
  }
  const std::uint64_t stored = h.compressed_size ? h.compressed_size : d.size;
  if (stored > d.size) throw truncated(d.file, d.size, stored);
  if (h.data_bytes() / kMaxDeflateRatio > stored)
    throw Error("'" + d.file.string() + "' is truncated or its header is corrupt: " + std::to_string(stored) +
                    " bytes of compressed data cannot hold the " + std::to_string(h.data_bytes()) +
                    " bytes of voxel data its header implies",
                "the file is incomplete or damaged; copy or export it again");
}

void read_raw(const MetaImageData& d, std::vector<char>& out) {
  std::ifstream in(d.file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(d.start));
  in.read(out.data(), static_cast<std::streamsize>(out.size()));
  if (static_cast<std::size_t>(in.gcount()) != out.size()) throw truncated(d.file, static_cast<std::uint64_t>(in.gcount()), out.size());
}

// Inflates the zlib stream at d.start into `out`, up to the stream's end (so that its checksum is
// checked) but never past one byte more than `out` holds: a stream longer than the header implies is
// not inflated further.
void read_compressed(const MetaImageHeader& h, const MetaImageData& d, std::vector<char>& out) {
  const std::string file = d.file.string();
  const std::uint64_t stored = h.compressed_size ? h.compressed_size : d.size;  // check_data_size: <= d.size
  std::ifstream in(d.file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(d.start));
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw out_of_memory(d.file);  // 15 + 32: zlib or gzip framing
  struct End {
    z_stream& z;
    ~End() { inflateEnd(&z); }
  } end{z};
  std::vector<char> chunk(std::size_t{1} << 20);
  std::uint64_t left = stored, produced = 0;
  char spill;  // where output beyond the header's size goes; one byte of it ends the read
  for (int ret = Z_OK; ret != Z_STREAM_END;) {
    if (z.avail_in == 0) {
      in.read(chunk.data(), static_cast<std::streamsize>(std::min<std::uint64_t>(chunk.size(), left)));
      const auto got = static_cast<std::uint64_t>(in.gcount());
      if (got == 0) break;
      left -= got;
      z.next_in = reinterpret_cast<Bytef*>(chunk.data());
      z.avail_in = static_cast<uInt>(got);
    }
    const bool full = produced == out.size();
    const auto room = full ? 1u : static_cast<uInt>(std::min<std::uint64_t>(out.size() - produced, 1u << 30));
    z.next_out = reinterpret_cast<Bytef*>(full ? &spill : out.data() + produced);
    z.avail_out = room;
    ret = inflate(&z, Z_NO_FLUSH);
    if (ret == Z_NEED_DICT || ret == Z_DATA_ERROR || ret == Z_MEM_ERROR || ret == Z_STREAM_ERROR)
      throw Error("cannot read the voxel data of '" + file + "': the compressed data is corrupt (zlib: " +
                      (z.msg ? z.msg : "error " + std::to_string(ret)) + ")",
                  "the file is damaged; copy or export it again");
    if (full && z.avail_out == 0) break;
    if (!full) produced += room - z.avail_out;
  }
  if (produced < out.size())
    throw Error("'" + file + "' is truncated: its compressed data holds " + std::to_string(produced) +
                    " bytes of voxel data, expected " + std::to_string(out.size()),
                "the file is incomplete; copy or export it again");
}

void read_text_values(const MetaImageData& d, std::vector<float>& out) {
  std::ifstream in(d.file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(d.start));
  for (std::size_t i = 0; i < out.size(); ++i) {
    double v;
    if (!(in >> v))
      throw Error("'" + d.file.string() + "' holds " + std::to_string(i) + " text values of voxel data, expected " +
                      std::to_string(out.size()),
                  "the file is truncated or its data is not numbers; export it again");
    out[i] = static_cast<float>(v);
  }
}

template <class T>
void convert(const char* in, bool swap, std::vector<float>& out) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, in + i * sizeof(T), sizeof(T));
    if (swap) std::reverse(raw, raw + sizeof(T));
    T v;
    std::memcpy(&v, raw, sizeof(T));
    out[i] = static_cast<float>(v);
  }
}

void convert_values(MetaElement e, const std::vector<char>& bytes, bool swap, std::vector<float>& out) {
  const char* in = bytes.data();
  switch (e) {
    case MetaElement::Int8: return convert<std::int8_t>(in, swap, out);
    case MetaElement::UInt8: return convert<std::uint8_t>(in, swap, out);
    case MetaElement::Int16: return convert<std::int16_t>(in, swap, out);
    case MetaElement::UInt16: return convert<std::uint16_t>(in, swap, out);
    case MetaElement::Int32: return convert<std::int32_t>(in, swap, out);
    case MetaElement::UInt32: return convert<std::uint32_t>(in, swap, out);
    case MetaElement::Int64: return convert<std::int64_t>(in, swap, out);
    case MetaElement::UInt64: return convert<std::uint64_t>(in, swap, out);
    case MetaElement::Float32: return convert<float>(in, swap, out);
    case MetaElement::Float64: return convert<double>(in, swap, out);
  }
}

Volume read_located(const std::filesystem::path& path, const MetaImageHeader& h, const MetaImageData& d) {
  Volume v;
  v.components = static_cast<int>(h.channels);
  double affine[3][4] = {};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) affine[r][c] = kFlip[r] * h.direction[3 * c + r] * h.spacing[c];
    affine[r][3] = kFlip[r] * h.offset[r];
  }
  v.grid = grid_from_affine(h.dims, affine, path.string());
  v.data.resize(h.value_count());
  if (!h.binary) {
    read_text_values(d, v.data);
    return v;
  }
  std::vector<char> bytes(h.data_bytes());
  if (h.compressed) read_compressed(h, d, bytes);
  else read_raw(d, bytes);
  convert_values(h.element, bytes, h.msb != (std::endian::native == std::endian::big), v.data);
  return v;
}

}  // namespace

std::filesystem::path raw_path_for(const std::filesystem::path& mhd_path) {
  auto raw = mhd_path;
  raw.replace_extension(".raw");
  return raw;
}

Volume read_metaimage(const std::filesystem::path& path, bool allow_outside_data) {
  const MetaImageHeader header = read_metaimage_header(path);
  const MetaImageData data = locate_metaimage_data(header, path, allow_outside_data);
  check_data_size(header, data);
  try {
    return read_located(path, header, data);
  } catch (const std::bad_alloc&) {
    throw out_of_memory(path);
  } catch (const std::length_error&) {
    throw out_of_memory(path);
  }
}

void write_metaimage(const Volume& volume, const std::filesystem::path& path, const std::filesystem::path& raw_path,
                     const std::string& final_raw_name) {
  const std::string name = path.string();
  const Grid& g = volume.grid;
  if (volume.data.size() != static_cast<std::size_t>(g.voxel_count()) * volume.components)
    throw Error("cannot write '" + name + "': the volume has the wrong number of values for " + g.describe(),
                "this is a bug in the node that made it");
  const bool local = path.extension() == ".mha" || path.extension() == ".MHA";
  int dims[3] = {static_cast<int>(g.dims[0]), static_cast<int>(g.dims[1]), static_cast<int>(g.dims[2])};
  vtkmetaio::MetaImage img(3, dims, g.spacing.data(), vtkmetaio::MET_FLOAT, volume.components,
                           const_cast<float*>(volume.data.data()));
  double offset[3], tm[9];
  for (int r = 0; r < 3; ++r) {
    offset[r] = kFlip[r] * g.origin[r];
    for (int c = 0; c < 3; ++c) tm[3 * c + r] = kFlip[r] * g.direction[3 * r + c];
  }
  img.Position(offset);
  img.TransformMatrix(tm);
  img.AnatomicalOrientation(orientation_letters(g).c_str());
  img.BinaryData(true);
  img.BinaryDataByteOrderMSB(false);
  // Never compressed, as ITK and elastix write them: deflating a field of hundreds of MB takes longer
  // than computing it. Compressed files are read; .nii.gz is the compressed format.
  img.CompressedData(false);
  std::string data_name = local ? "LOCAL" : (raw_path.empty() ? raw_path_for(path) : raw_path).filename().string();
  img.ElementDataFileName(data_name.c_str());
  if (!img.Write(name.c_str(), data_name.c_str()))
    throw Error("cannot write '" + name + "'", "check the disk space and that the folder is writable");
  if (local || final_raw_name.empty() || final_raw_name == data_name) return;
  // Point the header at the .raw's final name (it was written under a temporary one).
  std::string header = read_text(path);
  auto at = header.find("ElementDataFile = ");
  if (at == std::string::npos) throw Error("cannot write '" + name + "': MetaIO wrote no ElementDataFile line");
  auto end = header.find('\n', at);
  header.replace(at, end - at, "ElementDataFile = " + final_raw_name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << header;
  if (!out) throw Error("cannot write '" + name + "'", "check the disk space and that the folder is writable");
}

}  // namespace mf::nodes::io
