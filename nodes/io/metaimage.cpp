#include "nodes/io/metaimage.h"

#include <vtkmetaio/metaImage.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "framework/error.h"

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

// What MetaIO does not expose: where a .mha's data begins (after the ElementDataFile line) and the
// CompressedDataSize it wrote.
struct HeaderScan {
  std::uintmax_t data_offset = 0;
  std::uintmax_t compressed_size = 0;  // 0 if not given
};

HeaderScan scan_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  HeaderScan scan;
  while (std::getline(in, line)) {
    scan.data_offset += line.size() + 1;
    if (line.rfind("CompressedDataSize", 0) == 0) {
      auto eq = line.find('=');
      if (eq != std::string::npos) scan.compressed_size = std::strtoull(line.c_str() + eq + 1, nullptr, 10);
    }
    if (line.rfind("ElementDataFile", 0) == 0) break;
  }
  return scan;
}

void check_header(const vtkmetaio::MetaImage& img, const std::filesystem::path& path) {
  const std::string name = path.string();
  const int ndims = img.NDims();
  if (ndims < 2 || ndims > 4)
    throw Error("'" + name + "' has an unsupported dimension (NDims = " + std::to_string(ndims) + ")",
                "morphflow reads 2D and 3D MetaImages");
  for (int i = 0; i < ndims; ++i)
    if (img.DimSize(i) < 1)
      throw Error("'" + name + "' has a corrupt header (DimSize " + std::to_string(i) + " = " +
                      std::to_string(img.DimSize(i)) + ")",
                  "fix the DimSize line of the header");
  if (ndims == 4 && img.DimSize(3) > 1)
    throw Error("'" + name + "' is 4D (" + std::to_string(img.DimSize(3)) + " time points) but a 3D volume is required",
                "extract one volume first");
  if (img.ElementType() < vtkmetaio::MET_CHAR || img.ElementType() > vtkmetaio::MET_DOUBLE)
    throw Error("'" + name + "' has an unsupported ElementType", "use an integer or floating-point MET_ type");
  if (img.ElementNumberOfChannels() < 1)
    throw Error("'" + name + "' has a corrupt header (ElementNumberOfChannels < 1)", "fix the header");
  const std::string data_file = img.ElementDataFileName();
  if (data_file == "LIST" || data_file.find('%') != std::string::npos) return;  // MetaIO checks these
  std::uintmax_t expected = static_cast<std::uintmax_t>(img.ElementNumberOfChannels()) *
                            vtkmetaio::MET_ValueTypeSize[img.ElementType()];
  for (int i = 0; i < ndims; ++i) expected *= static_cast<std::uintmax_t>(img.DimSize(i));
  std::error_code ec;
  std::filesystem::path data_path = path;
  const HeaderScan scan = scan_header(path);
  std::uintmax_t start = 0;  // where the voxel data begins in data_path
  if (data_file == "LOCAL") {
    start = scan.data_offset;
  } else {
    data_path = std::filesystem::path(data_file).is_absolute() ? std::filesystem::path(data_file) : path.parent_path() / data_file;
    if (!std::filesystem::is_regular_file(data_path, ec))
      throw Error("cannot open '" + data_path.string() + "', the data file named by '" + name + "': no such file",
                  "keep the .raw file beside its .mhd header, or fix its ElementDataFile line");
    start = static_cast<std::uintmax_t>(std::max(0, img.HeaderSize()));
  }
  const auto size = std::filesystem::file_size(data_path, ec);
  // MetaIO reports short data but still succeeds, so the sizes are checked here.
  const std::uintmax_t stored = img.CompressedData() ? scan.compressed_size : expected;
  if (!ec && size < start + stored)
    throw Error("'" + data_path.string() + "' is truncated: " + std::to_string(size - std::min(size, start)) +
                    " bytes of voxel data, expected " + std::to_string(stored),
                "the file is incomplete; copy or export it again");
}

}  // namespace

std::filesystem::path raw_path_for(const std::filesystem::path& mhd_path) {
  auto raw = mhd_path;
  raw.replace_extension(".raw");
  return raw;
}

Volume read_metaimage(const std::filesystem::path& path) {
  require_file(path);
  const std::string name = path.string();
  vtkmetaio::MetaImage img;
  if (!img.Read(name.c_str(), false))
    throw Error("cannot read the MetaImage header of '" + name + "'",
                "the file is not a MetaImage or its header is corrupt (it needs NDims, DimSize, ElementType, "
                "ElementDataFile)");
  check_header(img, path);
  if (!img.Read(name.c_str(), true))
    throw Error("cannot read the voxel data of '" + name + "'", "the data is truncated or corrupt; export it again");

  const int ndims = img.NDims();
  Volume v;
  v.components = img.ElementNumberOfChannels();
  std::array<std::int64_t, 3> dims{img.DimSize(0), img.DimSize(1), ndims >= 3 ? img.DimSize(2) : 1};
  const int nd = std::min(ndims, 3);
  double affine[3][4] = {};
  const double* tm = img.TransformMatrix();
  for (int c = 0; c < 3; ++c) {
    const double spacing = c < nd ? img.ElementSpacing(c) : 1.0;
    for (int r = 0; r < 3; ++r) {
      // TransformMatrix lists axis c's direction (LPS) at [c * ndims + r].
      double lps = (c < nd && r < nd) ? tm[c * ndims + r] : (r == c ? 1.0 : 0.0);
      affine[r][c] = kFlip[r] * lps * spacing;
    }
  }
  for (int r = 0; r < 3; ++r) affine[r][3] = r < nd ? kFlip[r] * img.Position(r) : 0.0;
  v.grid = grid_from_affine(dims, affine, name);

  const auto n = static_cast<std::size_t>(v.grid.voxel_count()) * v.components;
  v.data.resize(n);
  for (std::size_t i = 0; i < n; ++i) v.data[i] = static_cast<float>(img.ElementData(static_cast<std::streamoff>(i)));
  return v;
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
  img.CompressedData(local);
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
