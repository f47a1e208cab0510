// framework/cache.cpp: store/lookup/load, damage detection (checksums, truncation), recovery during a
// run, verify, gc by size, clear, and size parsing/printing.
#include "framework/cache.h"

#include <nlohmann/json.hpp>

#include "framework/report.h"
#include "test_support.h"

namespace mf::test {

namespace {

Digest key_named(const std::string& name) { return Hasher().str(name).finish(); }

CacheEntry store_value(const Cache& cache, const Digest& key, const ValuePtr& v) {
  return cache.store(key, "test.node", 1, {"out"}, {v}, {v->digest()});
}

void flip_byte(const fs::path& path, std::uint64_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x5a);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(&c, 1);
}

// The last byte of the file lies in the last output's payload.
void flip_last_payload_byte(const fs::path& path) { flip_byte(path, fs::file_size(path) - 1); }

std::shared_ptr<Image> test_image() {
  return make_image(16, 12, 10, [](auto i, auto j, auto k) { return std::cos(0.2 * i) * 50 + j - 0.5 * k; });
}

}  // namespace

TEST_CASE("a stored value is found by its key and loads back identical", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  auto img = test_image();
  const auto key = key_named("a");
  CHECK_FALSE(cache.lookup(key));
  auto stored = store_value(cache, key, img);
  auto entry = cache.lookup(key);
  REQUIRE(entry);
  CHECK(entry->key == key);
  CHECK(entry->node_type == "test.node");
  CHECK(entry->node_version == 1);
  REQUIRE(entry->outputs.size() == 1);
  CHECK(entry->outputs[0].name == "out");
  CHECK(entry->outputs[0].type == "image");
  CHECK(entry->outputs[0].digest == img->digest());
  CHECK(entry->file_size == fs::file_size(cache.entry_path(key)));
  CHECK(entry->file_size == stored.file_size);
  auto back = cache.load(test_registry(), *entry, 0);
  CHECK(back->digest() == img->digest());
  CHECK(temp_files_under(dir.path()).empty());
}

TEST_CASE("an entry keeps the numbers of its outputs in the header", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  auto s = std::make_shared<Scalars>();
  s->set("dice", 0.875).set("hausdorff_mm", 2.5, "mm");
  store_value(cache, key_named("s"), s);
  auto entry = cache.lookup(key_named("s"));
  REQUIRE(entry);
  REQUIRE(entry->outputs.at(0).numbers.size() == 2);
  CHECK(entry->outputs[0].numbers[1].name == "hausdorff_mm");
  CHECK(entry->outputs[0].numbers[1].value == 2.5);
  CHECK(entry->outputs[0].numbers[1].unit == "mm");
}

TEST_CASE("a flipped payload byte is detected at load and the entry removed", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto key = key_named("a");
  store_value(cache, key, test_image());
  flip_last_payload_byte(cache.entry_path(key));
  auto entry = cache.lookup(key);  // the header is intact
  REQUIRE(entry);
  try {
    cache.load(test_registry(), *entry, 0);
    FAIL("loaded a damaged entry");
  } catch (const CorruptEntry& e) {
    const std::string what = e.what();
    CHECK(what.rfind("corrupt cache entry " + key.hex() + " (test.node, output 'out'): ", 0) == 0);
    const std::string tail = "; the entry was removed";
    REQUIRE(what.size() > tail.size());
    CHECK(what.compare(what.size() - tail.size(), tail.size(), tail) == 0);
  }
  CHECK_FALSE(fs::exists(cache.entry_path(key)));
}

TEST_CASE("a truncated entry is detected at lookup and removed", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto key = key_named("a");
  auto stored = store_value(cache, key, test_image());
  fs::resize_file(cache.entry_path(key), stored.file_size - 10);
  std::string problem;
  CHECK_FALSE(cache.lookup(key, &problem));
  CHECK(problem == "corrupt cache entry " + key.hex() + " (file is " + std::to_string(stored.file_size - 10) +
                       " bytes, header says " + std::to_string(stored.file_size) + ") was removed");
  CHECK_FALSE(fs::exists(cache.entry_path(key)));
}

TEST_CASE("a damaged header is detected at lookup and removed", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto key = key_named("a");
  store_value(cache, key, test_image());
  flip_byte(cache.entry_path(key), 20);  // inside the header (after magic and length)
  std::string problem;
  CHECK_FALSE(cache.lookup(key, &problem));
  CHECK(problem == "corrupt cache entry " + key.hex() + " (header checksum mismatch) was removed");
  CHECK_FALSE(fs::exists(cache.entry_path(key)));

  store_value(cache, key, test_image());
  flip_byte(cache.entry_path(key), 0);
  CHECK_FALSE(cache.lookup(key, &problem));
  CHECK(problem == "corrupt cache entry " + key.hex() + " (bad magic) was removed");

  store_value(cache, key, test_image());
  fs::resize_file(cache.entry_path(key), 3);
  CHECK_FALSE(cache.lookup(key, &problem));
  CHECK(problem.rfind("corrupt cache entry " + key.hex() + " (", 0) == 0);
  CHECK_FALSE(fs::exists(cache.entry_path(key)));
}

TEST_CASE("verify finds every damaged entry, removes it and leaves the rest", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  for (const char* name : {"a", "b", "c", "d"}) store_value(cache, key_named(name), test_image());
  CHECK(cache.verify(test_registry()).empty());
  flip_last_payload_byte(cache.entry_path(key_named("b")));
  fs::resize_file(cache.entry_path(key_named("c")), 100);
  auto bad = cache.verify(test_registry());
  REQUIRE(bad.size() == 2);
  // b's header is intact, so its payload is what fails; c's header already says the file is short.
  const bool b_first = bad[0].find(key_named("b").hex()) != std::string::npos;
  const std::string& about_b = b_first ? bad[0] : bad[1];
  const std::string& about_c = b_first ? bad[1] : bad[0];
  CHECK(about_b.rfind("corrupt cache entry " + key_named("b").hex() + " (test.node, output 'out'): ", 0) == 0);
  CHECK(about_c == key_named("c").hex() + ": truncated header");
  CHECK(cache.list().size() == 2);
  CHECK(cache.verify(test_registry()).empty());
}

TEST_CASE("gc removes the least recently used entries until the cache fits", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  std::vector<std::uint64_t> sizes;
  const auto now = fs::file_time_type::clock::now();
  const char* names[] = {"old", "middle", "new"};
  for (int i = 0; i < 3; ++i) {
    auto e = store_value(cache, key_named(names[i]), test_image());
    sizes.push_back(e.file_size);
    fs::last_write_time(cache.entry_path(key_named(names[i])), now - std::chrono::hours(3 - i));
  }
  CHECK(cache.gc(sizes[0] + sizes[1] + sizes[2]) == 0);
  CHECK(cache.list().size() == 3);
  CHECK(cache.gc(sizes[1] + sizes[2]) == sizes[0]);
  CHECK_FALSE(fs::exists(cache.entry_path(key_named("old"))));
  CHECK(fs::exists(cache.entry_path(key_named("middle"))));
  CHECK(fs::exists(cache.entry_path(key_named("new"))));
  CHECK(cache.gc(sizes[2]) == sizes[1]);
  CHECK(fs::exists(cache.entry_path(key_named("new"))));
  CHECK(cache.gc(0) == sizes[2]);
  CHECK(cache.list().empty());
}

TEST_CASE("a lookup marks an entry as recently used", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto now = fs::file_time_type::clock::now();
  auto a = store_value(cache, key_named("a"), test_image());
  auto b = store_value(cache, key_named("b"), test_image());
  fs::last_write_time(cache.entry_path(key_named("a")), now - std::chrono::hours(2));
  fs::last_write_time(cache.entry_path(key_named("b")), now - std::chrono::hours(1));
  REQUIRE(cache.lookup(key_named("a")));  // a is now the most recent
  CHECK(cache.gc(a.file_size) == b.file_size);
  CHECK(fs::exists(cache.entry_path(key_named("a"))));
}

TEST_CASE("clear empties the cache and it keeps working", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  store_value(cache, key_named("a"), test_image());
  cache.clear();
  CHECK(cache.list().empty());
  store_value(cache, key_named("b"), test_image());
  CHECK(cache.lookup(key_named("b")));
}

TEST_CASE("sizes parse with binary units and print readably", "[cache]") {
  CHECK(parse_size("1024") == std::optional<std::uint64_t>(1024));
  CHECK(parse_size("2K") == std::optional<std::uint64_t>(2048));
  CHECK(parse_size("500M") == std::optional<std::uint64_t>(500ull << 20));
  CHECK(parse_size("2G") == std::optional<std::uint64_t>(2ull << 30));
  CHECK(parse_size("1.5GiB") == std::optional<std::uint64_t>(3ull << 29));
  CHECK_FALSE(parse_size(""));
  CHECK_FALSE(parse_size("lots"));
  CHECK_FALSE(parse_size("5X"));
  CHECK_FALSE(parse_size("-1G"));
  CHECK(format_size(512) == "512 B");
  CHECK(format_size(1536) == "1.5 KiB");
  CHECK(format_size(3ull << 30) == "3.0 GiB");
}

// ---- recovery during a run ----

namespace {
const char* kChain =
    "morphflow: 1\n"
    "nodes:\n"
    "  src: {type: test.count, params: {tag: src, value: 5}}\n"
    "  mid: {type: test.count, in: {a: src.out}, params: {tag: mid}}\n"
    "  leaf: {type: test.count, in: {a: mid.out}, params: {tag: leaf}}\n"
    "outputs:\n  r: {from: mid.out, path: out/r.mfv}\n";
}

TEST_CASE("a corrupt entry loaded for an output is reported, removed and recomputed", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kChain);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  const auto expected = read_file(dir / "out/r.mfv");
  Cache cache(dir / "cache");
  const auto mid_key = record_of(first.report, "mid").key;
  flip_last_payload_byte(cache.entry_path(mid_key));
  fs::remove(dir / "out/r.mfv");  // so the run has to load mid's value

  auto second = run_graph(g, dir / "cache");
  INFO(statuses(second.report));
  CHECK(second.report.ok());
  const auto& mid = record_of(second.report, "mid");
  CHECK(mid.note.rfind("corrupt cache entry " + mid_key.hex() + " (test.count, output 'out'): ", 0) == 0);
  const std::string tail = "; the entry was removed; recomputed";
  REQUIRE(mid.note.size() > tail.size());
  CHECK(mid.note.compare(mid.note.size() - tail.size(), tail.size(), tail) == 0);
  CHECK(trace().runs_of("mid") == 2);
  CHECK(trace().runs_of("src") == 1);
  CHECK(trace().runs_of("leaf") == 1);
  CHECK(read_file(dir / "out/r.mfv") == expected);
  CHECK(cache.verify(test_registry()).empty());
  CHECK(cache.lookup(mid_key));

  auto third = run_graph(g, dir / "cache");
  CHECK(count_status(third.report, NodeStatus::Cached) == 3);
  CHECK(trace().runs_of("mid") == 2);
}

TEST_CASE("a node recomputed after its entry was found corrupt is reported as ran, not cached", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kChain);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  Cache cache(dir / "cache");
  flip_last_payload_byte(cache.entry_path(record_of(first.report, "mid").key));
  fs::remove(dir / "out/r.mfv");

  auto second = run_graph(g, dir / "cache");
  INFO(statuses(second.report));
  REQUIRE(trace().runs_of("mid") == 2);
  CHECK(status_of(second.report, "mid") == "ran");
  CHECK(status_of(second.report, "src") == "cached");
  CHECK(status_of(second.report, "leaf") == "cached");
  const auto j = nlohmann::json::parse(report_json(second.report));
  for (const auto& n : j.at("nodes"))
    CHECK(n.at("status") == (n.at("id") == "mid" ? "ran" : "cached"));
  CHECK(report_table(second.report).find("\nmid   test.count  ran      ") != std::string::npos);
}

TEST_CASE("a corrupt upstream entry needed by a changed consumer is recomputed", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kChain);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  Cache cache(dir / "cache");
  flip_last_payload_byte(cache.entry_path(record_of(first.report, "mid").key));
  Overrides o;
  o.set = {{"leaf.value", "2"}};
  auto second = run_graph(g, dir / "cache", {}, o);
  INFO(statuses(second.report));
  CHECK(second.report.ok());
  CHECK(status_of(second.report, "leaf") == "ran");
  CHECK(record_of(second.report, "leaf").numbers.at(0).value == 5 + 1 + 2);
  CHECK(record_of(second.report, "mid").note.find("recomputed") != std::string::npos);
  CHECK(trace().runs_of("mid") == 2);
  CHECK(cache.verify(test_registry()).empty());
}

TEST_CASE("a corrupt entry whose producer reads another cached entry recovers through both", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kChain);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  Cache cache(dir / "cache");
  flip_last_payload_byte(cache.entry_path(record_of(first.report, "mid").key));
  flip_last_payload_byte(cache.entry_path(record_of(first.report, "src").key));
  fs::remove(dir / "out/r.mfv");
  auto second = run_graph(g, dir / "cache");
  INFO(statuses(second.report));
  CHECK(second.report.ok());
  CHECK(trace().runs_of("src") == 2);
  CHECK(trace().runs_of("mid") == 2);
  CHECK(read_value("scalars", dir / "out/r.mfv")->digest() == scalars_of(6)->digest());
  CHECK(cache.verify(test_registry()).empty());
}

TEST_CASE("a truncated entry found at lookup is reported and the node reruns", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kChain);
  auto first = run_graph(g, dir / "cache");
  INFO("first run: " << statuses(first.report));
  REQUIRE(first.report.ok());
  REQUIRE(record_of(first.report, "leaf").outputs.size() == 1);
  Cache cache(dir / "cache");
  const auto key = record_of(first.report, "leaf").key;
  const auto size = fs::file_size(cache.entry_path(key));
  fs::resize_file(cache.entry_path(key), size - 1);
  auto second = run_graph(g, dir / "cache");
  const auto& leaf = record_of(second.report, "leaf");
  CHECK(status_name(leaf.status) == std::string("ran"));
  CHECK(leaf.note == "corrupt cache entry " + key.hex() + " (file is " + std::to_string(size - 1) + " bytes, header says " +
                         std::to_string(size) + ") was removed");
  CHECK(leaf.outputs == record_of(first.report, "leaf").outputs);
  CHECK(cache.verify(test_registry()).empty());
}

TEST_CASE("consumers that find the same corrupt entry at once recompute it once", "[cache][recovery]") {
  trace().reset();
  TempDir dir;
  // src sleeps while it is recomputed, so that the other consumers ask for it meanwhile.
  std::string yaml = "morphflow: 1\nnodes:\n  src: {type: test.sleep, params: {tag: src, ms: 200}}\n";
  for (int i = 0; i < 4; ++i)
    yaml += "  c" + std::to_string(i) + ": {type: test.count, in: {a: src.out}, params: {tag: c" + std::to_string(i) + "}}\n";
  auto g = write_yaml(dir, "g.yaml", yaml);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  Cache cache(dir / "cache");
  flip_last_payload_byte(cache.entry_path(record_of(first.report, "src").key));
  Overrides o;
  for (int i = 0; i < 4; ++i) o.set.push_back({"c" + std::to_string(i) + ".salt", "1"});
  RunOptions opt;
  opt.threads = 4;
  auto second = run_graph(g, dir / "cache", opt, o);
  INFO(statuses(second.report));
  CHECK(second.report.ok());
  CHECK(trace().runs_of("src") == 2);
  for (int i = 0; i < 4; ++i) CHECK(trace().runs_of("c" + std::to_string(i)) == 2);
  CHECK(record_of(second.report, "src").outputs == record_of(first.report, "src").outputs);
  CHECK(cache.verify(test_registry()).empty());
}

namespace {
// A value type that only some registries know (as a plugin's type would be).
class Blob final : public Value {
 public:
  static constexpr const char* kTypeName = "test.blob";
  std::string bytes;
  std::string_view type_name() const override { return kTypeName; }
  Digest digest() const override { return Hasher().str(kTypeName).str(bytes).finish(); }
  void encode(ByteWriter& out) const override { out.put_str(bytes); }
  std::string summary() const override { return "blob of " + std::to_string(bytes.size()) + " bytes"; }
  static ValuePtr decode(ByteReader& in) {
    auto b = std::make_shared<Blob>();
    b->bytes = in.get_str();
    return b;
  }
};
}  // namespace

TEST_CASE("verify without the plugin that registers a type leaves that type's entries alone", "[cache]") {
  TempDir dir;
  Cache cache(dir / "cache");
  Registry with_type;
  register_builtin(with_type);
  with_type.add_type({Blob::kTypeName, "test-only type", &Blob::decode});
  auto blob = std::make_shared<Blob>();
  blob->bytes = std::string(1000, 'b');
  store_value(cache, key_named("blob"), blob);
  store_value(cache, key_named("img"), test_image());
  // The built-in registry cannot decode a blob: that says nothing about damage.
  CHECK(cache.verify(test_registry()).empty());
  CHECK(fs::exists(cache.entry_path(key_named("blob"))));
  CHECK(cache.verify(with_type).empty());
  flip_last_payload_byte(cache.entry_path(key_named("blob")));
  CHECK(cache.verify(with_type).size() == 1);
  CHECK_FALSE(fs::exists(cache.entry_path(key_named("blob"))));
}

TEST_CASE("a reader holding a header loads the entry another process stored over it since, and removes nothing", "[cache][concurrency]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto key = key_named("same key");
  // Two writers of one key whose results differ in size (a nondeterministic node): the second renames
  // its file over the first after the reader's lookup.
  auto small = make_image(4, 4, 4, [](auto i, auto, auto) { return i; });
  auto large = test_image();
  store_value(cache, key, small);
  const auto seen = cache.lookup(key);
  REQUIRE(seen);
  store_value(cache, key, large);
  const auto back = cache.load(test_registry(), *seen, 0);
  CHECK(back->digest() == large->digest());
  CHECK(fs::exists(cache.entry_path(key)));
  CHECK(cache.verify(test_registry()).empty());
}

TEST_CASE("a damaged entry found by one reader is not removed once a good one has replaced it", "[cache][concurrency]") {
  TempDir dir;
  Cache cache(dir / "cache");
  const auto key = key_named("k");
  auto img = test_image();
  store_value(cache, key, img);
  const auto seen = cache.lookup(key);
  REQUIRE(seen);
  // The reader's file is damaged in place; then a writer renames a good entry over it. The reader's
  // load reads the new file by its descriptor, so it succeeds, and the good file stays.
  flip_last_payload_byte(cache.entry_path(key));
  store_value(cache, key, img);
  CHECK(cache.load(test_registry(), *seen, 0)->digest() == img->digest());
  CHECK(cache.lookup(key));
}

}  // namespace mf::test
