// framework/registry.cpp: name suggestions, reader/writer choice by extension, atomic writes, the .mfv format.
#include "framework/registry.h"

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

}  // namespace mf::test
