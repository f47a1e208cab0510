#include "nodes/io/stl.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <string_view>

#include "framework/error.h"
#include "framework/memory_limit.h"
#include "nodes/io/text_lines.h"
#include "nodes/io/volume.h"

namespace mf::nodes::io {

namespace {

constexpr std::size_t kHeader = 80, kFacet = 50;  // binary STL: 80-byte header, uint32 count, 50-byte facets
// What reading holds per corner: its coordinates (24 bytes), the merge's sort order, first use and point id
// (3 x 8), stable_sort's buffer (8), its point (at most 24) and its place in a triangle (8).
constexpr std::uint64_t kBytesPerCorner = 88;
const char* const kCorrupt = "the file is truncated or corrupt; export it again";

// Corners with identical coordinates become one point, numbered in order of first use. The coordinates
// are finite, so the order is a strict weak order.
Surface merge_corners(const std::vector<std::array<double, 3>>& corners) {
  std::vector<std::size_t> order(corners.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return corners[a] < corners[b]; });
  std::vector<std::size_t> first(corners.size());
  std::size_t distinct = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const bool repeat = i > 0 && corners[order[i]] == corners[order[i - 1]];
    first[order[i]] = repeat ? first[order[i - 1]] : order[i];
    distinct += !repeat;
  }
  Surface s;
  s.points.reserve(distinct);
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

void require_corner_memory(const std::filesystem::path& path, std::uint64_t corners, const std::string& what) {
  std::string asker = "'";  // appended, not "'" + ...: GCC 12 warns falsely about that
  asker += path.string() + "' (" + what + ")";
  require_memory(checked_product({corners, kBytesPerCorner}), asker);
}

// The facets after the header, whose count the file's size has confirmed.
std::vector<std::array<double, 3>> binary_corners(std::ifstream& in, const std::filesystem::path& path, std::uint32_t count) {
  require_corner_memory(path, 3 * std::uint64_t{count}, "binary STL: " + std::to_string(count) + " facets");
  std::vector<std::array<double, 3>> corners(3 * static_cast<std::size_t>(count));
  std::vector<char> chunk(kFacet * 4096);
  in.seekg(kHeader + 4);
  for (std::size_t f = 0; f < count; ++f) {
    const std::size_t in_chunk = f % 4096;
    if (in_chunk == 0) {
      const std::size_t n = kFacet * std::min<std::size_t>(4096, count - f);
      if (!in.read(chunk.data(), static_cast<std::streamsize>(n)))
        throw Error("cannot read '" + path.string() + "': it ended while being read", "check the file and the disk");
    }
    const char* facet = chunk.data() + kFacet * in_chunk + 12;  // after the normal
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) {
        float v;
        std::memcpy(&v, facet + 12 * c + 4 * a, 4);
        if (!std::isfinite(v))
          throw Error("'" + path.string() + "': facet " + std::to_string(f + 1) + " of " + std::to_string(count) +
                          " has a corner coordinate that is not finite (" + std::to_string(v) + ")",
                      kCorrupt);
        corners[3 * f + c][a] = v;
      }
  }
  return corners;
}

// The words of an ASCII STL line; none on a "solid NAME" or "endsolid NAME" line, whose name may be anything.
std::vector<std::string_view> stl_words(std::string_view line) {
  auto words = split_whitespace(line);
  if (!words.empty() && (words[0] == "solid" || words[0] == "endsolid")) words.clear();
  return words;
}

// The three numbers after each "vertex" (a first pass counts them, so what is held is bounded by the file's
// vertices, not grown blindly); facet and loop words are not checked.
std::vector<std::array<double, 3>> ascii_corners(const std::filesystem::path& path) {
  const std::string format = "ASCII STL";
  std::string line;
  std::uint64_t count = 0;
  for (TextLines lines(path, format); lines.next(line);)
    for (auto word : stl_words(line)) count += word == "vertex";
  if (count == 0 || count % 3 != 0)
    throw Error("'" + path.string() + "' has " + std::to_string(count) + " vertices, not a positive multiple of 3",
                "the ASCII STL is truncated or malformed; export it again");
  require_corner_memory(path, count, "ASCII STL: " + std::to_string(count) + " vertices");
  std::vector<std::array<double, 3>> corners;
  corners.reserve(static_cast<std::size_t>(count));
  TextLines lines(path, format);
  std::vector<std::string_view> words;
  std::size_t w = 0;
  auto next_word = [&](std::string_view& word) {
    while (w == words.size()) {
      if (!lines.next(line)) return false;
      words = stl_words(line), w = 0;
    }
    word = words[w++];
    return true;
  };
  const char* help = "the ASCII STL is malformed; export it again";
  std::string_view word;
  while (corners.size() < count && next_word(word)) {
    if (word != "vertex") continue;
    std::array<double, 3> x{};
    for (auto& v : x) {
      if (!next_word(word))
        throw Error("'" + path.string() + "': vertex " + std::to_string(corners.size() + 1) + " does not have three numbers", help);
      if (!parse_double(word, v) || !std::isfinite(v))
        lines.fail("vertex " + std::to_string(corners.size() + 1) + " has '" + quote(word) + "', not a finite number", help);
    }
    corners.push_back(x);
  }
  if (corners.size() != count)  // the file changed since its vertices were counted
    throw Error("'" + path.string() + "' changed while it was read", "read it again once it is written");
  return corners;
}

}  // namespace

Surface read_stl(const std::filesystem::path& path) {
  require_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path.string() + "'", "check that the file is readable");
  const std::uint64_t size = std::filesystem::file_size(path);
  char head[kHeader + 4] = {};
  in.read(head, sizeof head);
  if (size >= kHeader + 4) {
    std::uint32_t count;
    std::memcpy(&count, head + kHeader, 4);
    if (size == kHeader + 4 + kFacet * std::uint64_t{count}) {
      if (count == 0) throw Error("'" + path.string() + "' has no facets", "give a non-empty surface");
      return merge_corners(binary_corners(in, path, count));
    }
  }
  if (std::string_view(head, static_cast<std::size_t>(std::min<std::uint64_t>(size, sizeof head))).substr(0, 5) == "solid")
    return merge_corners(ascii_corners(path));
  throw Error("'" + path.string() + "' is not an STL file: " + std::to_string(size) +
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
