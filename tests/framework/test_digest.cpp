// framework/digest.cpp: hex round trip, the streaming hasher's field framing and canonical doubles.
#include "framework/digest.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace mf {

TEST_CASE("a digest survives the round trip through hex", "[digest]") {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 100; ++i) {
    Digest d{rng(), rng()};
    const std::string hex = d.hex();
    CHECK(hex.size() == 32);
    CHECK(hex.find_first_not_of("0123456789abcdef") == std::string::npos);
    CHECK(Digest::from_hex(hex) == d);
  }
}

TEST_CASE("hex puts the high word first with leading zeros", "[digest]") {
  CHECK(Digest{0x1, 0xabcdef}.hex() == "00000000000000010000000000abcdef");
  CHECK(Digest{0xffffffffffffffffULL, 0}.hex() == "ffffffffffffffff0000000000000000");
}

TEST_CASE("malformed hex gives the empty digest", "[digest]") {
  CHECK(Digest::from_hex("").empty());
  CHECK(Digest::from_hex("0123").empty());
  CHECK(Digest::from_hex("0000000000000001000000000000000g").empty());
  CHECK(Digest::from_hex("00000000000000010000000000abcdef0").empty());
}

TEST_CASE("the hasher is deterministic and sensitive to every byte", "[digest]") {
  auto h = [](const std::string& s) { return Hasher().str(s).finish(); };
  CHECK(h("abc") == h("abc"));
  CHECK_FALSE(h("abc") == h("abd"));
  CHECK_FALSE(h("abc").empty());
}

TEST_CASE("length-prefixed strings cannot alias across field boundaries", "[digest]") {
  CHECK_FALSE(Hasher().str("ab").str("c").finish() == Hasher().str("a").str("bc").finish());
}

TEST_CASE("equal doubles hash equally: negative zero and every NaN", "[digest]") {
  CHECK(Hasher().f64(0.0).finish() == Hasher().f64(-0.0).finish());
  const double nan1 = std::numeric_limits<double>::quiet_NaN();
  const double nan2 = -std::nan("0x123");
  CHECK(Hasher().f64(nan1).finish() == Hasher().f64(nan2).finish());
  CHECK_FALSE(Hasher().f64(1.0).finish() == Hasher().f64(std::nextafter(1.0, 2.0)).finish());
}

TEST_CASE("one-shot digests and checksums depend on every byte", "[digest]") {
  const std::string data(1000, 'x');
  CHECK(digest_of(data.data(), data.size()) == digest_of(data.data(), data.size()));
  CHECK_FALSE(digest_of(data.data(), data.size()) == digest_of(data.data(), data.size() - 1));
  CHECK(checksum64(data.data(), data.size()) == checksum64(data.data(), data.size()));
  CHECK_FALSE(checksum64(data.data(), data.size()) == checksum64(data.data() + 1, data.size() - 1));
}

}  // namespace mf
