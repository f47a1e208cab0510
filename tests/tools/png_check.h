// Decoding the PNGs the tests make or read (8-bit RGB or RGBA, any filter), with zlib, to look at pixels.
#pragma once
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>
#include <zlib.h>

namespace mf::test {

struct DecodedPng {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;  ///< rows top to bottom, `channels` per pixel
};

inline std::uint32_t be32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

/// Empty `pixels` when the bytes are not a PNG this decoder reads.
inline DecodedPng decode_png(const std::string& png) {
  DecodedPng out;
  if (png.size() < 8 || png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) return out;
  std::string idat;
  int depth = 0, colour = 0;
  for (std::size_t at = 8; at + 8 <= png.size();) {
    const auto len = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    if (type == "IHDR") {
      out.width = static_cast<int>(be32(png, at + 8));
      out.height = static_cast<int>(be32(png, at + 12));
      depth = std::uint8_t(png[at + 16]);
      colour = std::uint8_t(png[at + 17]);
    } else if (type == "IDAT") {
      idat += png.substr(at + 8, len);
    }
    at += 12 + len;
  }
  out.channels = colour == 2 ? 3 : colour == 6 ? 4 : 0;
  if (depth != 8 || out.channels == 0) return out;
  const std::size_t stride = static_cast<std::size_t>(out.width) * out.channels;
  std::vector<std::uint8_t> raw((stride + 1) * out.height);
  uLongf size = raw.size();
  if (uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK || size != raw.size()) return out;
  out.pixels.resize(stride * out.height);
  const int bpp = out.channels;
  for (int y = 0; y < out.height; ++y) {
    const std::uint8_t filter = raw[y * (stride + 1)];
    const std::uint8_t* in = &raw[y * (stride + 1) + 1];
    std::uint8_t* row = &out.pixels[y * stride];
    const std::uint8_t* up = y ? &out.pixels[(y - 1) * stride] : nullptr;
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= std::size_t(bpp) ? row[x - bpp] : 0, b = up ? up[x] : 0, c = (up && x >= std::size_t(bpp)) ? up[x - bpp] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      else if (filter == 2) pred = b;
      else if (filter == 3) pred = (a + b) / 2;
      else if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      row[x] = static_cast<std::uint8_t>(in[x] + pred);
    }
  }
  return out;
}

}  // namespace mf::test
