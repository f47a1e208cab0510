// framework/registry.cpp: name suggestions, reader/writer choice by extension, atomic writes, the .mfv format.
#include "framework/registry.h"

#include <cstring>
#include <sstream>

#include "framework/memory_limit.h"
#include "framework/packed.h"
#include "test_support.h"

namespace mf::test {

TEST_CASE("the nearest name is suggested for a typo and nothing for a stranger", "[registry]") {
  const std::vector<std::string> ids{"image.smooth", "image.stats", "image.arith", "image.phantom"};
  CHECK(Registry::nearest("image.smoth", ids) == "image.smooth");
  CHECK(Registry::nearest("image.stat", ids) == "image.stats");
  CHECK(Registry::nearest("imag.arith", ids) == "image.arith");
  CHECK(Registry::nearest("register.ffd_level", ids).empty());
  CHECK(Registry::nearest("x", {}).empty());
}

TEST_CASE("extensions match case-insensitively and the longest one wins", "[registry]") {
  CHECK(path_has_extension("a/b/IMG.MFV", ".mfv"));
  CHECK_FALSE(path_has_extension("a/b/img.mfv.bak", ".mfv"));
  CHECK_FALSE(path_has_extension(".mfv", ".mfv"));
  Registry r;
  r.add_type({"thing", "", nullptr});
  r.add_reader({"thing", {".gz"}, nullptr});
  r.add_reader({"thing", {".nii.gz", ".nii"}, nullptr});
  REQUIRE(r.reader_for("thing", "x.nii.gz"));
  CHECK(r.reader_for("thing", "x.nii.gz")->extensions.front() == ".nii.gz");
  CHECK(r.reader_for("thing", "x.tar.gz")->extensions.front() == ".gz");
  CHECK(r.reader_for("other", "x.nii.gz") == nullptr);
  CHECK(r.reader_for("thing", "x.txt") == nullptr);
}

TEST_CASE("a node type is refused when registered twice or when its port type is unknown", "[registry]") {
  Registry r;
  register_builtin(r);
  try {
    r.add(count_node());
    r.add(count_node());
    FAIL("registered twice");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "node type 'test.count' is registered twice");
    CHECK(e.help() == "give the plugin's node a different id");
  }
  Registry bare;
  try {
    bare.add(count_node());
    FAIL("registered with an unknown port type");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "node type 'test.count' port 'a' uses unregistered value type 'scalars'");
  }
}

TEST_CASE("an atomic write leaves the whole file or nothing", "[registry]") {
  TempDir dir;
  const auto path = dir / "sub/out.txt";
  write_atomically(path, ".txt", [](const fs::path& tmp) { write_file(tmp, "complete"); });
  CHECK(read_file(path) == "complete");
  CHECK_THROWS_WITH(write_atomically(path, ".txt",
                                     [](const fs::path& tmp) {
                                       write_file(tmp, "half");
                                       throw std::runtime_error("disk full");
                                     }),
                    "disk full");
  CHECK(read_file(path) == "complete");
  CHECK(temp_files_under(dir.path()).empty());
}

TEST_CASE("every built-in type round-trips through its .mfv file", "[registry]") {
  TempDir dir;
  auto img = make_image(3, 4, 5, [](auto i, auto j, auto k) { return i + 10 * j + 100 * k + 0.5; });
  img->grid.spacing = {0.5, 1.5, 2.0};
  img->grid.origin = {-1, 2, 3};
  write_value(*img, dir / "img.mfv");
  auto back = read_value("image", dir / "img.mfv");
  CHECK(back->digest() == img->digest());
  auto s = scalars_of(3.25);
  write_value(*s, dir / "s.mfv");
  CHECK(read_value("scalars", dir / "s.mfv")->digest() == s->digest());
}

TEST_CASE("a .mfv file of another type is refused with both type names", "[registry]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "s.mfv");
  const auto path = (dir / "s.mfv").string();
  try {
    read_value("image", dir / "s.mfv");
    FAIL("read a scalars file as an image");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "'" + path + "' holds a value of type scalars, not image");
    CHECK(e.help() == "connect it to an input of type scalars");
  }
  write_file(dir / "junk.mfv", "this is not a morphflow file");
  CHECK_THROWS_WITH(read_value("image", dir / "junk.mfv"),
                    "'" + (dir / "junk.mfv").string() + "' is not a readable morphflow .mfv file: bad magic");
  write_file(dir / "short.mfv", "MF");
  CHECK_THROWS_WITH(read_value("image", dir / "short.mfv"),
                    "'" + (dir / "short.mfv").string() + "' is not a readable morphflow .mfv file: bad magic");
}

TEST_CASE("a reader is chosen by the name given, else by content when the name has no known extension", "[registry]") {
  TempDir dir;
  Registry r;
  r.add_type({"thing", "", nullptr});
  auto by = [](const char* tag) {
    return [tag](std::span<const char> b) { return b.size() >= 5 && std::string_view(b.data(), 5) == tag; };
  };
  r.add_reader({"thing", {".thg"}, nullptr});
  r.add_reader({"thing", {".alt"}, nullptr, by("THING")});
  r.add_reader({"other", {".oth"}, nullptr, by("OTHER")});
  write_file(dir / "blob", "THING and more");
  write_file(dir / "named.thg", "OTHER, but the name decides");
  write_file(dir / "strange", "neither");
  fs::create_symlink(dir / "blob", dir / "link");
  REQUIRE(r.reader_for("thing", dir / "blob"));
  CHECK(r.reader_for("thing", dir / "blob")->extensions.front() == ".alt");
  CHECK(r.reader_for("thing", dir / "link")->extensions.front() == ".alt");
  CHECK(r.reader_for("thing", dir / "named.thg")->extensions.front() == ".thg");
  CHECK(r.reader_for("other", dir / "blob") == nullptr);
  CHECK(r.reader_for("thing", dir / "strange") == nullptr);
  CHECK(r.reader_for("thing", dir / "absent") == nullptr);
  CHECK(r.readers_for(dir / "blob") == std::vector<const FileReader*>{&r.readers()[1]});
  CHECK(r.readers_for(dir / "x.oth") == std::vector<const FileReader*>{&r.readers()[2]});
  CHECK(r.readers_for(dir / "strange").empty());
  CHECK(readable_formats(r) == "readable extensions: .thg .alt .oth; recognised by content whatever the name: .alt, .oth");
  CHECK(readable_formats(r, "thing") == "readable extensions: .thg .alt; recognised by content whatever the name: .alt");
}

TEST_CASE("an .mfv file without its extension is read by its content", "[registry]") {
  TempDir dir;
  auto img = make_image(3, 4, 5, [](auto i, auto j, auto k) { return i - j + k; });
  write_value(*img, dir / "img.mfv");
  fs::rename(dir / "img.mfv", dir / "SHA256-s1234--abcdef");
  REQUIRE(test_registry().reader_for("image", dir / "SHA256-s1234--abcdef"));
  CHECK(read_value("image", dir / "SHA256-s1234--abcdef")->digest() == img->digest());
  CHECK(test_registry().reader_for("mesh", dir / "SHA256-s1234--abcdef")->extensions == std::vector<std::string>{".mfv"});
}

TEST_CASE("a truncated .mfv file says so and how long it should be, whatever type is asked for", "[registry]") {
  TempDir dir;
  auto img = make_image(8, 8, 8, [](auto i, auto j, auto k) { return std::sin(i + 2.0 * j + 3.0 * k); });
  write_value(*img, dir / "full.mfv");
  const auto full = read_file(dir / "full.mfv");
  REQUIRE(full.size() > 200);
  write_file(dir / "cut.mfv", full.substr(0, 200));
  const std::string cut = (dir / "cut.mfv").string();
  const std::string message =
      "'" + cut + "' is truncated or damaged: expected " + std::to_string(full.size()) + " bytes, found 200";
  for (const char* type : {"image", "field", "scalars"}) {
    INFO(type);
    try {
      read_value(type, dir / "cut.mfv");
      FAIL("read a truncated file");
    } catch (const Error& e) {
      CHECK(std::string(e.what()) == message);
      CHECK(e.help() == "the file was cut short (an interrupted write, copy or download): write or copy it again");
    }
  }
  // Cut inside the header: the type name is 5 bytes ("image"), the sizes 24 more.
  write_file(dir / "head.mfv", full.substr(0, 30));
  CHECK_THROWS_WITH(read_value("field", dir / "head.mfv"),
                    "'" + (dir / "head.mfv").string() + "' is truncated or damaged: expected at least 45 bytes, found 30");
  // Longer than it should be is damage too (e.g. two files concatenated).
  write_file(dir / "long.mfv", full + "x");
  CHECK_THROWS_WITH(read_value("image", dir / "long.mfv"),
                    "'" + (dir / "long.mfv").string() + "' is truncated or damaged: expected " +
                        std::to_string(full.size()) + " bytes, found " + std::to_string(full.size() + 1));
}

TEST_CASE("an .mfv file in the earlier layout, sizes at the end, is still read", "[registry]") {
  TempDir dir;
  auto s = scalars_of(2.5);
  std::ostringstream out;
  out.write("MFVALUE2", 8);
  const std::uint64_t name_len = 7;
  out.write(reinterpret_cast<const char*>(&name_len), 8);
  out.write("scalars", 7);
  const PackedInfo info = write_packed(*s, out);
  out.write(reinterpret_cast<const char*>(&info), sizeof info);
  write_file(dir / "old.mfv", out.str());
  CHECK(read_value("scalars", dir / "old.mfv")->digest() == s->digest());
  write_file(dir / "cut.mfv", out.str().substr(0, out.str().size() - 3));
  CHECK_THROWS_WITH(read_value("scalars", dir / "cut.mfv"),
                    "'" + (dir / "cut.mfv").string() + "' is not a readable morphflow .mfv file: truncated or damaged (its " +
                        std::to_string(out.str().size() - 3) + " bytes do not match its trailer)");
}

TEST_CASE("an .mfv file that would decode to more than the memory limit is refused before it is read", "[registry]") {
  TempDir dir;
  write_value(*make_image(4, 4, 4, [](auto, auto, auto) { return 1.0; }), dir / "img.mfv");
  auto bytes = read_file(dir / "img.mfv");
  const std::uint64_t raw_size = 1ull << 40;  // PackedInfo::raw_size follows the 5-byte type name
  std::memcpy(&bytes[16 + 5], &raw_size, 8);
  write_file(dir / "img.mfv", bytes);
  set_max_memory(1ull << 30);
  CHECK_THROWS_WITH(read_value("image", dir / "img.mfv"),
                    "'" + (dir / "img.mfv").string() +
                        "' (decoded image) needs 1.0 TiB of memory, more than the limit of 1.0 GiB");
  set_max_memory(0);
}

}  // namespace mf::test
