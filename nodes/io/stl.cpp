#include "nodes/io/stl.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>
#include <sstream>

#include "framework/error.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace {

constexpr std::size_t kHeader = 80, kFacet = 50;  // binary STL: 80-byte header, uint32 count, 50-byte facets

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'", "check that the file is readable");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Corners with identical coordinates become one point, numbered in order of first use.
Surface merge_corners(const std::vector<std::array<double, 3>>& corners) {
  std::vector<std::size_t> order(corners.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return corners[a] < corners[b]; });
  std::vector<std::size_t> first(corners.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    first[order[i]] = i > 0 && corners[order[i]] == corners[order[i - 1]] ? first[order[i - 1]] : order[i];
  Surface s;
  std::vector<std::int64_t> id(corners.size(), -1);
  s.triangles.resize(corners.size() / 3);
  for (std::size_t c = 0; c < corners.size(); ++c) {
    auto& point = id[first[c]];
    if (point < 0) {
      point = static_cast<std::int64_t>(s.points.size());
      s.points.push_back(corners[c]);
    }
    s.triangles[c / 3][c % 3] = point;
  }
  return s;
}

std::vector<std::array<double, 3>> binary_corners(const std::string& bytes, std::uint32_t count) {
  std::vector<std::array<double, 3>> corners(3 * static_cast<std::size_t>(count));
  for (std::size_t f = 0; f < count; ++f) {
    const char* facet = bytes.data() + kHeader + 4 + kFacet * f + 12;  // after the normal
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) {
        float v;
        std::memcpy(&v, facet + 12 * c + 4 * a, 4);
        corners[3 * f + c][a] = v;
      }
  }
  return corners;
}

std::vector<std::array<double, 3>> ascii_corners(const std::string& bytes, const std::filesystem::path& path) {
  std::istringstream in(bytes);
  std::vector<std::array<double, 3>> corners;
  std::string word;
  while (in >> word) {
    if (word != "vertex") continue;
    std::array<double, 3> x{};
    if (!(in >> x[0] >> x[1] >> x[2]) || !std::isfinite(x[0] + x[1] + x[2]))
      throw Error("'" + path.string() + "': vertex " + std::to_string(corners.size()) + " does not have three numbers",
                  "the ASCII STL is malformed; export it again");
    corners.push_back(x);
  }
  if (corners.empty() || corners.size() % 3 != 0)
    throw Error("'" + path.string() + "' has " + std::to_string(corners.size()) + " vertices, not a positive multiple of 3",
                "the ASCII STL is truncated or malformed; export it again");
  return corners;
}

}  // namespace

Surface read_stl(const std::filesystem::path& path) {
  require_file(path);
  const std::string bytes = read_bytes(path);
  if (bytes.size() >= kHeader + 4) {
    std::uint32_t count;
    std::memcpy(&count, bytes.data() + kHeader, 4);
    if (bytes.size() == kHeader + 4 + kFacet * static_cast<std::size_t>(count)) {
      if (count == 0) throw Error("'" + path.string() + "' has no facets", "give a non-empty surface");
      return merge_corners(binary_corners(bytes, count));
    }
  }
  if (bytes.rfind("solid", 0) == 0) return merge_corners(ascii_corners(bytes, path));
  throw Error("'" + path.string() + "' is not an STL file: " + std::to_string(bytes.size()) +
                  " bytes, neither a binary STL's 84 + 50 per facet nor ASCII 'solid ...'",
              "the file is truncated or of another format");
}

void write_stl(const Surface& surface, const std::filesystem::path& path) {
  if (surface.triangles.size() > 0xffffffffu)
    throw Error("the surface has more triangles than a binary STL can count (2^32 - 1)", "write a .vtp instead");
  std::string bytes(kHeader + 4 + kFacet * surface.triangles.size(), '\0');
  const std::string title = "binary STL written by morphflow, mm";
  std::memcpy(bytes.data(), title.data(), title.size());
  const auto count = static_cast<std::uint32_t>(surface.triangles.size());
  std::memcpy(bytes.data() + kHeader, &count, 4);
  for (std::size_t f = 0; f < surface.triangles.size(); ++f) {
    const auto& t = surface.triangles[f];
    const auto &a = surface.points[t[0]], &b = surface.points[t[1]], &c = surface.points[t[2]];
    std::array<double, 3> n{(b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
                            (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
                            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])};
    const double len = std::hypot(n[0], n[1], n[2]);
    float values[12];
    for (int k = 0; k < 3; ++k) values[k] = len > 0 ? static_cast<float>(n[k] / len) : 0.0f;
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) values[3 + 3 * v + k] = static_cast<float>(surface.points[t[v]][k]);
    std::memcpy(bytes.data() + kHeader + 4 + kFacet * f, values, sizeof values);
  }
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush())
    throw Error("cannot write '" + path.string() + "'", "check the disk space and that the folder is writable");
}

}  // namespace mf::nodes::io
