// framework/run.cpp: scheduling order and concurrency, failure handling, cancellation, cache keys,
// early cutoff, incremental reruns and variants that share a prefix.
#include "framework/run.h"

#include <nlohmann/json.hpp>

#include "framework/report.h"
#include "test_support.h"

namespace mf::test {

namespace {

RunOptions threads(int n) {
  RunOptions o;
  o.threads = n;
  return o;
}

Digest key_of(const RunReport& report, const std::string& id) { return record_of(report, id).key; }

}  // namespace

// ---- scheduling ----

TEST_CASE("a node starts only after every node it reads has ended", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  top: {type: test.count, params: {tag: top}}\n"
                      "  left: {type: test.count, in: {a: top.out}, params: {tag: left}}\n"
                      "  right: {type: test.count, in: {a: top.out}, params: {tag: right, value: 2}}\n"
                      "  join: {type: test.count, in: {a: left.out, b: right.out}, params: {tag: join}}\n"
                      "  tail: {type: test.count, in: {a: join.out}, params: {tag: tail}}\n"
                      "  bound: {type: test.count, params: {tag: bound, value: {from: right.out, key: value}}}\n");
  auto run = run_graph(g, dir / "cache", threads(4));
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  const std::vector<std::pair<std::string, std::string>> edges{
      {"top", "left"}, {"top", "right"}, {"left", "join"}, {"right", "join"}, {"join", "tail"}, {"right", "bound"}};
  for (const auto& [from, to] : edges) {
    INFO(from << " -> " << to);
    const int end = trace().position("end:" + from), start = trace().position("start:" + to);
    REQUIRE(end >= 0);
    REQUIRE(start >= 0);
    CHECK(end < start);
  }
  CHECK(trace().total_runs == 6);
  // top = 1, left = 2, right = 3, join = 1 + 2 + 3, tail = 1 + 6, bound = value of right.
  CHECK(record_of(run.report, "tail").numbers.at(0).value == 7);
  CHECK(record_of(run.report, "bound").numbers.at(0).value == 3);
}

TEST_CASE("every node is processed exactly once even when the roots finish fast", "[run]") {
  // 100 roots, then one consumer of each: early roots may finish while the scheduler is still starting
  // the later ones, and each consumer must start once, when its root ends. (A scheduler that rescans the
  // counts after starting roots fails this only when that race happens, hence several attempts.)
  std::string yaml = "morphflow: 1\nnodes:\n";
  for (int i = 0; i < 100; ++i) yaml += "  r" + std::to_string(i) + ": {type: test.count, params: {value: " + std::to_string(i) + "}}\n";
  for (int i = 0; i < 100; ++i)
    yaml += "  c" + std::to_string(i) + ": {type: test.count, in: {a: r" + std::to_string(i) + ".out}, params: {tag: c}}\n";
  for (int attempt = 0; attempt < 5; ++attempt) {
    trace().reset();
    TempDir dir;
    auto run = run_graph(write_yaml(dir, "g.yaml", yaml), dir / "cache", threads(4));
    INFO("attempt " << attempt << ": " << statuses(run.report));
    CHECK(trace().total_runs == 200);
    CHECK(count_status(run.report, NodeStatus::Ran) == 200);
    int doubled = 0;
    for (const auto& r : run.report.nodes) doubled += r.outputs.size() != 1;
    CHECK(doubled == 0);
  }
}

TEST_CASE("two independent nodes overlap in time with two threads", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  one: {type: test.sleep, params: {tag: one, ms: 100, await_peers: 2}}\n"
                      "  two: {type: test.sleep, params: {tag: two, ms: 100, await_peers: 2}}\n");
  auto run = run_graph(g, dir / "cache", threads(2));
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  std::lock_guard lock(trace().mutex);
  const auto& s = trace().starts;
  const auto& e = trace().ends;
  CHECK(s.at("one") < e.at("two"));
  CHECK(s.at("two") < e.at("one"));
}

TEST_CASE("with one thread independent nodes run one after the other", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  one: {type: test.sleep, params: {tag: one, ms: 20}}\n"
                      "  two: {type: test.sleep, params: {tag: two, ms: 20}}\n"
                      "  three: {type: test.sleep, params: {tag: three, ms: 20}}\n");
  auto run = run_graph(g, dir / "cache", threads(1));
  REQUIRE(run.report.ok());
  std::lock_guard lock(trace().mutex);
  std::vector<std::pair<Clock::time_point, Clock::time_point>> intervals;
  for (const auto& [tag, start] : trace().starts) intervals.push_back({start, trace().ends.at(tag)});
  std::sort(intervals.begin(), intervals.end());
  REQUIRE(intervals.size() == 3);
  for (std::size_t i = 1; i < intervals.size(); ++i) CHECK(intervals[i - 1].second <= intervals[i].first);
}

TEST_CASE("a failing node skips its descendants and stops the rest", "[run]") {
  trace().reset();
  TempDir dir;
  // `bad` fails once `wait` is spinning, and `wait` spins until the failure cancels it.
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  bad: {type: test.fail, params: {tag: bad, after_spin: true}}\n"
                      "  child: {type: test.count, in: {a: bad.out}, params: {tag: child}}\n"
                      "  grandchild: {type: test.count, in: {a: child.out}, params: {tag: grandchild}}\n"
                      "  wait: {type: test.spin, params: {tag: wait}}\n"
                      "  after: {type: test.count, in: {a: wait.out}, params: {tag: after}}\n");
  auto run = run_graph(g, dir / "cache", threads(2));
  INFO(statuses(run.report));
  CHECK_FALSE(run.report.ok());
  CHECK_FALSE(run.report.cancelled);
  const auto& bad = record_of(run.report, "bad");
  CHECK(status_name(bad.status) == std::string("failed"));
  CHECK(bad.error == "deliberate failure");
  CHECK(bad.help == "this test node always fails");
  CHECK(status_of(run.report, "child") == "skipped");
  CHECK(record_of(run.report, "child").note == "upstream 'bad' failed");
  CHECK(status_of(run.report, "grandchild") == "skipped");
  CHECK(record_of(run.report, "grandchild").note == "upstream 'child' skipped");
  CHECK(status_of(run.report, "wait") == "skipped");
  CHECK(record_of(run.report, "wait").note == "cancelled while running");
  CHECK(status_of(run.report, "after") == "skipped");
  CHECK(trace().runs_of("child") == 0);
  CHECK(trace().runs_of("after") == 0);
}

TEST_CASE("with keep_going the independent branch still finishes", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  bad: {type: test.fail, params: {tag: bad}}\n"
                      "  child: {type: test.count, in: {a: bad.out}, params: {tag: child}}\n"
                      "  one: {type: test.count, params: {tag: one}}\n"
                      "  two: {type: test.count, in: {a: one.out}, params: {tag: two}}\n"
                      "  three: {type: test.count, in: {a: two.out}, params: {tag: three}}\n");
  RunOptions o;
  o.threads = 2;
  o.keep_going = true;
  auto run = run_graph(g, dir / "cache", o);
  INFO(statuses(run.report));
  CHECK_FALSE(run.report.ok());
  CHECK(status_of(run.report, "bad") == "failed");
  CHECK(status_of(run.report, "child") == "skipped");
  CHECK(status_of(run.report, "one") == "ran");
  CHECK(status_of(run.report, "two") == "ran");
  CHECK(status_of(run.report, "three") == "ran");
  CHECK(record_of(run.report, "three").numbers.at(0).value == 3);
}

TEST_CASE("a failed node is not cached: the next run tries it again", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  bad: {type: test.fail, params: {tag: bad}}\n");
  run_graph(g, dir / "cache");
  auto second = run_graph(g, dir / "cache");
  CHECK(status_of(second.report, "bad") == "failed");
  CHECK(trace().runs_of("bad") == 2);
  CHECK(cache_entry_count(dir / "cache") == 0);
}

TEST_CASE("a failing output writer fails the output, not the run's other outputs", "[run]") {
  trace().reset();
  TempDir dir;
  write_file(dir / "blocker", "a file where a folder is needed");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  a: {type: test.count, params: {tag: a}}\n"
                      "outputs:\n"
                      "  bad: {from: a.out, path: blocker/a.mfv}\n"
                      "  good: {from: a.out, path: out/a.mfv}\n");
  auto run = run_graph(g, dir / "cache");
  REQUIRE(run.report.outputs.size() == 2);
  CHECK(run.report.outputs[0].status == "failed");
  CHECK_FALSE(run.report.outputs[0].error.empty());
  CHECK(run.report.outputs[1].status == "written");
  CHECK_FALSE(run.report.ok());
  CHECK(fs::exists(dir / "out/a.mfv"));
}

// ---- cancellation ----

TEST_CASE("cancelling stops a running node and leaves no partial entry or file", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {tag: src}}\n"
                      "  spin: {type: test.spin, in: {a: src.out}, params: {tag: spin}}\n"
                      "  after: {type: test.count, in: {a: spin.out}, params: {tag: after}}\n"
                      "outputs:\n"
                      "  first: {from: src.out, path: out/first.mfv}\n"
                      "  spun: {from: spin.out, path: out/spun.mfv}\n"
                      "  last: {from: after.out, path: out/last.mfv}\n");
  std::atomic<bool> cancel{false};
  std::thread canceller([&] {
    const auto give_up = Clock::now() + std::chrono::seconds(30);
    while (!trace().spinning && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    cancel = true;
  });
  RunOptions o;
  o.threads = 2;
  o.cancel = &cancel;
  auto run = run_graph(g, dir / "cache", o);
  canceller.join();
  INFO(statuses(run.report));
  CHECK(run.report.cancelled);
  CHECK_FALSE(run.report.ok());
  CHECK(status_of(run.report, "src") == "ran");
  CHECK(status_of(run.report, "spin") == "skipped");
  CHECK(record_of(run.report, "spin").note == "cancelled while running");
  CHECK(status_of(run.report, "after") == "skipped");
  CHECK(trace().runs_of("after") == 0);
  Cache cache(dir / "cache");
  CHECK(cache.lookup(key_of(run.report, "src")));
  CHECK_FALSE(fs::exists(cache.entry_path(key_of(run.report, "spin"))));
  CHECK(cache_entry_count(dir / "cache") == 1);
  CHECK(fs::exists(dir / "out/first.mfv"));
  CHECK_FALSE(fs::exists(dir / "out/spun.mfv"));
  CHECK_FALSE(fs::exists(dir / "out/last.mfv"));
  CHECK(temp_files_under(dir.path()).empty());

  // Running again continues from what was finished.
  trace().release = true;
  auto again = run_graph(g, dir / "cache", threads(2));
  INFO(statuses(again.report));
  CHECK(again.report.ok());
  CHECK(status_of(again.report, "src") == "cached");
  CHECK(status_of(again.report, "spin") == "ran");
  CHECK(trace().runs_of("src") == 1);
  CHECK(fs::exists(dir / "out/last.mfv"));
}

TEST_CASE("a run cancelled before it starts runs nothing", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n"
                      "  a: {type: test.count, params: {tag: a}}\n"
                      "  b: {type: test.count, in: {a: a.out}, params: {tag: b}}\n");
  std::atomic<bool> cancel{true};
  RunOptions o;
  o.cancel = &cancel;
  auto run = run_graph(g, dir / "cache", o);
  CHECK(run.report.cancelled);
  CHECK(trace().total_runs == 0);
  CHECK(status_of(run.report, "a") == "skipped");
  CHECK(record_of(run.report, "a").note == "cancelled");
  CHECK(cache_entry_count(dir / "cache") == 0);
}

// ---- cache keys ----

TEST_CASE("the key does not depend on the order params are written in", "[run][key]") {
  TempDir dir;
  auto g1 = write_yaml(dir, "g1.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: 2, tag: t, salt: 3}}\n");
  auto g2 = write_yaml(dir, "g2.yaml",
                       "morphflow: 1\nnodes:\n  a:\n    type: test.count\n    params:\n      salt: 3\n      tag: t\n      value: 2\n");
  auto r1 = run_graph(g1, dir / "c1");
  auto r2 = run_graph(g2, dir / "c2");
  CHECK(key_of(r1.report, "a") == key_of(r2.report, "a"));
}

TEST_CASE("an explicit default gives the same key as an omitted one", "[run][key]") {
  TempDir dir;
  auto g1 = write_yaml(dir, "g1.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count}\n");
  auto g2 = write_yaml(dir, "g2.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: 1, tag: '', salt: 0}}\n");
  auto r1 = run_graph(g1, dir / "cache");
  auto r2 = run_graph(g2, dir / "cache");
  CHECK(key_of(r1.report, "a") == key_of(r2.report, "a"));
  CHECK(status_of(r2.report, "a") == "cached");
}

TEST_CASE("1, 1.0 and 1e0 for a float param give one key", "[run][key]") {
  TempDir dir;
  std::vector<Digest> keys;
  for (const char* text : {"1", "1.0", "1e0", "1.000", "+1"}) {
    auto g = write_yaml(dir, "g.yaml", std::string("morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: ") + text + "}}\n");
    keys.push_back(key_of(run_graph(g, dir / "cache").report, "a"));
  }
  for (const auto& k : keys) CHECK(k == keys.front());
}

TEST_CASE("2 and 2.0 for an int param give one key", "[run][key]") {
  TempDir dir;
  auto g1 = write_yaml(dir, "g1.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {salt: 2}}\n");
  auto g2 = write_yaml(dir, "g2.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {salt: 2.0}}\n");
  CHECK(key_of(run_graph(g1, dir / "cache").report, "a") == key_of(run_graph(g2, dir / "cache").report, "a"));
}

TEST_CASE("a different param value gives a different key", "[run][key]") {
  TempDir dir;
  auto g1 = write_yaml(dir, "g1.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: 1}}\n");
  auto g2 = write_yaml(dir, "g2.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: 1.0000000001}}\n");
  auto g3 = write_yaml(dir, "g3.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {tag: x}}\n");
  const auto k1 = key_of(run_graph(g1, dir / "cache").report, "a");
  const auto k2 = key_of(run_graph(g2, dir / "cache").report, "a");
  const auto k3 = key_of(run_graph(g3, dir / "cache").report, "a");
  CHECK_FALSE(k1 == k2);
  CHECK_FALSE(k1 == k3);
}

TEST_CASE("a different node version, input or absent input gives a different key", "[run][key]") {
  const NodeType v1 = count_node(1), v2 = count_node(2);
  const std::vector<ParamValue> params{1.0, std::string(), std::int64_t{0}};
  const Digest x{1, 2}, y{1, 3};
  const auto base = node_key(v1, params, {x, {}});
  CHECK(node_key(v1, params, {x, {}}) == base);
  CHECK_FALSE(node_key(v2, params, {x, {}}) == base);
  CHECK_FALSE(node_key(v1, params, {y, {}}) == base);
  CHECK_FALSE(node_key(v1, params, {{}, x}) == base);
  CHECK_FALSE(node_key(v1, params, {x, x}) == base);
  CHECK_FALSE(node_key(v1, {1.0, std::string(), std::int64_t{1}}, {x, {}}) == base);
  NodeType renamed = v1;
  renamed.id = "test.other";
  CHECK_FALSE(node_key(renamed, params, {x, {}}) == base);
}

TEST_CASE("keys do not depend on the graph file, node ids, input paths or thread count", "[run][key]") {
  TempDir dir;
  write_value(*scalars_of(7), dir / "one/x.mfv");
  write_value(*scalars_of(7), dir / "two/elsewhere.mfv");
  auto g1 = write_yaml(dir, "one/g.yaml",
                       "morphflow: 1\ninputs:\n  x: {type: scalars, default: x.mfv}\n"
                       "nodes:\n"
                       "  alpha: {type: test.count, in: {a: x}, params: {value: 2}}\n"
                       "  beta: {type: test.count, in: {a: alpha.out}}\n");
  auto g2 = write_yaml(dir, "two/other_name.yaml",
                       "morphflow: 1\ninputs:\n  data: {type: scalars, default: elsewhere.mfv}\n"
                       "nodes:\n"
                       "  first: {type: test.count, in: {a: data}, params: {value: 2}}\n"
                       "  second: {type: test.count, in: {a: first.out}}\n");
  auto r1 = run_graph(g1, dir / "c1", threads(1));
  auto r2 = run_graph(g2, dir / "c2", threads(2));
  CHECK(key_of(r1.report, "alpha") == key_of(r2.report, "first"));
  CHECK(key_of(r1.report, "beta") == key_of(r2.report, "second"));
  // And so the second graph is entirely cached in the first one's cache.
  auto r3 = run_graph(g2, dir / "c1", threads(3));
  CHECK(count_status(r3.report, NodeStatus::Cached) == 2);
}

// ---- early cutoff ----

TEST_CASE("a node rebuilt with an identical output does not rerun its consumers", "[run][cutoff]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {tag: src}}\n"
                      "  mid: {type: test.count, in: {a: src.out}, params: {tag: mid, salt: 0}}\n"
                      "  leaf: {type: test.count, in: {a: mid.out}, params: {tag: leaf}}\n"
                      "  leaf2: {type: test.count, in: {a: leaf.out}, params: {tag: leaf2}}\n");
  run_graph(g, dir / "cache");
  Overrides salted;
  salted.set = {{"mid.salt", "1"}};
  auto second = run_graph(g, dir / "cache", {}, salted);
  INFO(statuses(second.report));
  CHECK(status_of(second.report, "src") == "cached");
  CHECK(status_of(second.report, "mid") == "ran");
  CHECK(status_of(second.report, "leaf") == "cached");
  CHECK(status_of(second.report, "leaf2") == "cached");
  CHECK(trace().runs_of("mid") == 2);
  CHECK(trace().runs_of("leaf") == 1);
  CHECK(trace().runs_of("leaf2") == 1);
}

TEST_CASE("changing image.arith's constant while b is connected reruns only the arith node", "[run][cutoff]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [12, 10, 8], seed: 4}}\n"
                      "  s: {type: image.smooth, in: {image: p.image}}\n"
                      "  d: {type: image.arith, in: {a: p.image, b: s.smoothed}, params: {op: subtract, constant: 0}}\n"
                      "  st: {type: image.stats, in: {image: d.result}}\n");
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  Overrides o;
  o.set = {{"d.constant", "5"}};
  auto second = run_graph(g, dir / "cache", {}, o);
  INFO(statuses(second.report));
  CHECK(status_of(second.report, "p") == "cached");
  CHECK(status_of(second.report, "s") == "cached");
  CHECK(status_of(second.report, "d") == "ran");
  CHECK(status_of(second.report, "st") == "cached");
  CHECK(record_of(second.report, "d").outputs == record_of(first.report, "d").outputs);
  CHECK_FALSE(key_of(second.report, "d") == key_of(first.report, "d"));
}

TEST_CASE("an output nothing reads leaves memory once stored; the report still has it", "[run][memory]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n"
                      "  p: {type: test.pair, params: {tag: p, value: 4}}\n"
                      "  c: {type: test.count, in: {a: p.kept}, params: {tag: c}}\n");
  auto run = run_graph(g, dir / "cache", threads(1));
  REQUIRE(run.report.ok());
  CHECK(trace().spare_alive == 0);  // dropped before c ran, though the run was not over
  const auto& p = record_of(run.report, "p");
  REQUIRE(p.summaries.size() == 2);
  CHECK(p.summaries[1].find("value=-4") != std::string::npos);
  // Read by a node, it stays until that node has it.
  trace().reset();
  auto g2 = write_yaml(dir, "g2.yaml",
                       "morphflow: 1\nnodes:\n"
                       "  p: {type: test.pair, params: {tag: p, value: 5}}\n"
                       "  c: {type: test.count, in: {a: p.kept, b: p.spare}, params: {tag: c}}\n");
  auto second = run_graph(g2, dir / "cache", threads(1));
  REQUIRE(second.report.ok());
  CHECK(trace().spare_alive == 1);
  CHECK(record_of(second.report, "c").summaries.at(0).find("value=1") != std::string::npos);  // 1 + 5 - 5
}

// ---- incremental reruns ----

TEST_CASE("when nothing changed nothing runs", "[run][incremental]") {
  trace().reset();
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n"
                      "  a: {type: test.count, in: {a: x}, params: {tag: a}}\n"
                      "  b: {type: test.count, in: {a: a.out}, params: {tag: b}}\n"
                      "outputs:\n  r: {from: b.out, path: out/r.mfv}\n");
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  CHECK(first.report.outputs.at(0).status == "written");
  const auto mtime = fs::last_write_time(dir / "out/r.mfv");
  auto second = run_graph(g, dir / "cache");
  INFO(statuses(second.report));
  CHECK(count_status(second.report, NodeStatus::Cached) == 2);
  CHECK(trace().total_runs == 2);
  CHECK(second.report.outputs.at(0).status == "unchanged");
  CHECK(fs::last_write_time(dir / "out/r.mfv") == mtime);
}

TEST_CASE("a deleted output file is written again from the cache", "[run][incremental]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n  a: {type: test.count, params: {tag: a, value: 3}}\n"
                      "outputs:\n  r: {from: a.out, path: out/r.mfv}\n");
  run_graph(g, dir / "cache");
  fs::remove(dir / "out/r.mfv");
  auto second = run_graph(g, dir / "cache");
  CHECK(status_of(second.report, "a") == "cached");
  CHECK(second.report.outputs.at(0).status == "written");
  CHECK(trace().runs_of("a") == 1);
  CHECK(read_value("scalars", dir / "out/r.mfv")->digest() == scalars_of(3)->digest());
}

TEST_CASE("when an input file changes only its downstream reruns", "[run][incremental]") {
  trace().reset();
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  write_value(*scalars_of(10), dir / "y.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  x: {type: scalars, default: x.mfv}\n"
                      "  y: {type: scalars, default: y.mfv}\n"
                      "nodes:\n"
                      "  fx: {type: test.count, in: {a: x}, params: {tag: fx}}\n"
                      "  gx: {type: test.count, in: {a: fx.out}, params: {tag: gx}}\n"
                      "  fy: {type: test.count, in: {a: y}, params: {tag: fy}}\n"
                      "  both: {type: test.count, in: {a: gx.out, b: fy.out}, params: {tag: both}}\n");
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  write_value(*scalars_of(2), dir / "x.mfv");
  auto second = run_graph(g, dir / "cache");
  INFO(statuses(second.report));
  CHECK(status_of(second.report, "fx") == "ran");
  CHECK(status_of(second.report, "gx") == "ran");
  CHECK(status_of(second.report, "fy") == "cached");
  CHECK(status_of(second.report, "both") == "ran");
  CHECK(trace().runs_of("fy") == 1);
  CHECK(record_of(second.report, "both").numbers.at(0).value == (2 + 1 + 1) + (10 + 1) + 1);
}

TEST_CASE("an input file rewritten with the same content reruns nothing", "[run][incremental]") {
  trace().reset();
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n  a: {type: test.count, in: {a: x}, params: {tag: a}}\n");
  run_graph(g, dir / "cache");
  write_value(*scalars_of(1), dir / "x.mfv");  // new inode and mtime, same decoded content
  auto second = run_graph(g, dir / "cache");
  CHECK(status_of(second.report, "a") == "cached");
  CHECK(trace().runs_of("a") == 1);
}

TEST_CASE("the no-change rerun of a 20-node image graph runs nothing", "[run][incremental]") {
  TempDir dir;
  write_value(*make_image(24, 24, 24, [](auto i, auto j, auto k) { return std::sin(0.3 * i) + j * 0.1 + k * k * 0.01; }),
              dir / "img.mfv");
  std::string yaml = "morphflow: 1\ninputs:\n  img: {type: image, default: img.mfv}\nnodes:\n";
  for (int i = 1; i <= 8; ++i)
    yaml += "  s" + std::to_string(i) + ": {type: image.smooth, in: {image: img}, params: {sigma_mm: " +
            std::to_string(0.5 * i) + "}}\n";
  for (int i = 1; i <= 6; ++i)
    yaml += "  d" + std::to_string(i) + ": {type: image.arith, in: {a: s" + std::to_string(i) + ".smoothed, b: s" +
            std::to_string(i + 1) + ".smoothed}, params: {op: abs_diff}}\n";
  for (int i = 1; i <= 6; ++i)
    yaml += "  st" + std::to_string(i) + ": {type: image.stats, in: {image: d" + std::to_string(i) + ".result}}\n";
  yaml += "outputs:\n  last: {from: d6.result, path: out/d6.mfv}\n";
  auto g = write_yaml(dir, "g.yaml", yaml);
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.nodes.size() == 20);
  REQUIRE(count_status(first.report, NodeStatus::Ran) == 20);

  const auto t0 = Clock::now();
  auto second = run_graph(g, dir / "cache");
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  WARN("no-change rerun of the 20-node graph (load + run, in process): " << seconds * 1000 << " ms");
  CHECK(count_status(second.report, NodeStatus::Cached) == 20);
  CHECK(second.report.outputs.at(0).status == "unchanged");
}

// ---- variants ----

TEST_CASE("variants run their shared upstream prefix once", "[run][variants]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {tag: src, value: 1}}\n"
                      "  pre: {type: test.count, in: {a: src.out}, params: {tag: pre, value: 1}}\n"
                      "  mid: {type: test.count, in: {a: pre.out}, params: {tag: mid, value: 1}}\n"
                      "  leaf: {type: test.count, in: {a: mid.out}, params: {tag: leaf, value: 0}}\n"
                      "variants:\n"
                      "  two: {mid: {params: {value: 2}}}\n"
                      "  ten: {mid: {params: {value: 10}}}\n");
  auto run = run_graph(g, dir / "cache", threads(2));
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  CHECK(trace().runs_of("src") == 1);
  CHECK(trace().runs_of("pre") == 1);
  CHECK(trace().runs_of("mid") == 3);
  CHECK(trace().runs_of("leaf") == 3);
  CHECK(record_of(run.report, "leaf", "base").numbers.at(0).value == 3);
  CHECK(record_of(run.report, "leaf", "two").numbers.at(0).value == 4);
  CHECK(record_of(run.report, "leaf", "ten").numbers.at(0).value == 12);

  CHECK(comparison_csv(run.report) ==
        "variant,src.out.value,pre.out.value,mid.out.value,leaf.out.value\n"
        "base,1,2,3,3\n"
        "two,1,2,4,4\n"
        "ten,1,2,12,12\n");
  // The shared prefix's scalars once above; the table keeps only what differs.
  CHECK(comparison_markdown(run.report) ==
        "Same in all 3 variants: src.out.value = 1, pre.out.value = 2\n\n"
        "| variant | mid.out.value | leaf.out.value |\n"
        "|---|---:|---:|\n"
        "| base | 3 | 3 |\n"
        "| two | 4 | 4 |\n"
        "| ten | 12 | 12 |\n");
}

TEST_CASE("a sweep runs one variant per value and shares the prefix", "[run][variants]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {tag: src}}\n"
                      "  mid: {type: test.count, in: {a: src.out}, params: {tag: mid}}\n");
  Overrides o;
  o.sweeps = {{"mid.value", "0.5,1.5,2.5,3.5"}};
  auto run = run_graph(g, dir / "cache", {}, o);
  REQUIRE(run.report.ok());
  CHECK(trace().runs_of("src") == 1);
  CHECK(trace().runs_of("mid") == 4);
  const auto csv = comparison_csv(run.report);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 5);
  CHECK(csv.find("mid.value=2.5,1,3.5\n") != std::string::npos);
}

TEST_CASE("a graph without variants has no comparison table", "[run][variants]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count}\n");
  auto run = run_graph(g, dir / "cache");
  CHECK(comparison_csv(run.report).empty());
  CHECK(comparison_markdown(run.report).empty());
}

// ---- param bindings at run time ----

TEST_CASE("a bound param takes the upstream number and reruns when it changes", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {tag: src, value: 4}}\n"
                      "  use: {type: test.count, params: {tag: use, value: {from: src.out, key: value}}}\n");
  auto first = run_graph(g, dir / "cache");
  REQUIRE(first.report.ok());
  CHECK(record_of(first.report, "use").numbers.at(0).value == 4);
  CHECK(record_of(first.report, "use").params.at(0) == std::pair<std::string, std::string>{"value", "4"});
  Overrides o;
  o.set = {{"src.value", "6"}};
  auto second = run_graph(g, dir / "cache", {}, o);
  CHECK(status_of(second.report, "use") == "ran");
  CHECK(record_of(second.report, "use").numbers.at(0).value == 6);
  auto third = run_graph(g, dir / "cache", {}, o);
  CHECK(count_status(third.report, NodeStatus::Cached) == 2);
}

TEST_CASE("a bound param whose number is missing or out of range fails the node", "[run]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {value: 400}}\n"
                      "  missing: {type: test.count, params: {value: {from: src.out, key: lambda}}}\n"
                      "  range: {type: test.count, params: {salt: {from: src.out, key: value}}}\n");
  RunOptions o;
  o.keep_going = true;
  auto run = run_graph(g, dir / "cache", o);
  const auto& missing = record_of(run.report, "missing");
  CHECK(status_name(missing.status) == std::string("failed"));
  CHECK(missing.error == "param 'value' is bound to 'lambda' of src.out, which has no such number");
  CHECK(missing.help == "it has: value");
  const auto& range = record_of(run.report, "range");
  CHECK(range.error == "param 'salt' = 400 (from src.out) is above 100");
  CHECK(range.help == "changes the key, not the output");
}

TEST_CASE("an input file that cannot be read fails the run before any node runs", "[run]") {
  trace().reset();
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n  a: {type: test.count, in: {a: x}, params: {tag: a}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  write_file(dir / "x.mfv", "damaged after the graph was loaded");
  Cache cache(dir / "cache");
  auto report = run_pipeline(test_registry(), pipe, cache, {});
  CHECK_FALSE(report.ok());
  CHECK(trace().total_runs == 0);
  REQUIRE(report.nodes.size() == 2);
  CHECK(report.nodes[0].id == "(inputs)");
  CHECK(status_name(report.nodes[0].status) == std::string("failed"));
  CHECK(report.nodes[0].error == "'" + (dir / "x.mfv").string() + "' is not a readable morphflow .mfv file: bad magic");
  CHECK(status_of(report, "a") == "skipped");
  CHECK(record_of(report, "a").note == "graph input could not be read");
}

}  // namespace mf::test

// ---- warnings and resources ----

namespace mf::test {

namespace {

// An Abaqus tetrahedron listed clockwise (inverted) with a node set, which .node files cannot hold.
const char* kInvertedTet =
    "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n"
    "*Element, type=C3D4\n1, 1, 3, 2, 4\n"
    "*Nset, nset=base\n1, 2, 3\n";

struct NoParams {};
TestOut bad_alloc_run(const TestIn&, const NoParams&, const Context&) { throw std::bad_alloc(); }
TestOut length_error_run(const TestIn&, const NoParams&, const Context&) {
  std::vector<float> v;
  v.resize(v.max_size() + 1);  // throws std::length_error("vector::_M_default_append")
  return {};
}

}  // namespace

TEST_CASE("results that cannot be stored in the cache are warned about per node and for the run", "[run][warnings]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n"
                      "  a: {type: test.count, params: {tag: a}}\n"
                      "  b: {type: test.count, in: {a: a.out}, params: {tag: b}}\n"
                      "outputs:\n  r: {from: b.out, path: out/r.mfv}\n");
  auto pipe = load_pipeline(test_registry(), g);
  Cache cache(dir / "cache");
  // As a read-only or full cache would: no entry and no run record can be written.
  fs::remove_all(dir / "cache" / "objects");
  write_file(dir / "cache" / "objects", "a file where the cache needs a folder");
  write_file(dir / "cache" / "runs", "likewise");
  auto report = run_pipeline(test_registry(), pipe, cache, {});
  INFO(statuses(report));
  CHECK(report.ok());
  CHECK(fs::exists(dir / "out/r.mfv"));
  for (const char* id : {"a", "b"}) {
    const auto& r = record_of(report, id);
    CHECK(r.cache_write_failed);
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].rfind("result not cached: ", 0) == 0);
  }
  REQUIRE(report.warnings.size() == 2);
  const std::string root = (dir / "cache").string();
  CHECK(report.warnings[0].rfind("2 of 2 node results were not stored in the cache " + root + " (", 0) == 0);
  CHECK_THAT(report.warnings[0], Catch::EndsWith("); the next run computes them again\n"
                                                 "help: free space in the cache folder or make it writable, or pass --cache DIR"));
  CHECK(report.warnings[1].rfind("the run record was not saved in the cache (", 0) == 0);

  const auto j = nlohmann::json::parse(report_json(report));
  CHECK(j.at("warnings") == nlohmann::json(report.warnings));
  for (const auto& n : j.at("nodes")) {
    CHECK(n.at("cache_write_failed") == true);
    CHECK(n.at("warnings").size() == 1);
  }
  const auto table = report_table(report);
  CHECK(table.find("\nwarning: " + report.warnings[0] + "\n") != std::string::npos);
  CHECK(table.find("out.value=1; warning: result not cached: ") != std::string::npos);
}

TEST_CASE("a cache that stores everything gives no warnings", "[run][warnings]") {
  trace().reset();
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {tag: a}}\n");
  auto run = run_graph(g, dir / "cache");
  CHECK(run.report.warnings.empty());
  CHECK(record_of(run.report, "a").warnings.empty());
  CHECK_FALSE(record_of(run.report, "a").cache_write_failed);
  CHECK(report_table(run.report).find("warning") == std::string::npos);
}

TEST_CASE("a graph input's reader warnings and an output writer's warnings are in the report", "[run][warnings]") {
  TempDir dir;
  write_file(dir / "tet.inp", kInvertedTet);
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  m: {type: mesh, default: tet.inp}\n"
                      "outputs:\n  o: {from: m, path: out/tet.node}\n");
  auto run = run_graph(g, dir / "cache");
  INFO(statuses(run.report));
  CHECK(run.report.ok());
  CHECK(fs::exists(dir / "out/tet.node"));
  REQUIRE(run.report.inputs.size() == 1);
  const auto& in = run.report.inputs[0];
  CHECK(in.name == "m");
  CHECK(in.path == (dir / "tet.inp").string());
  REQUIRE(in.warnings.size() == 1);
  CHECK(in.warnings[0] == "'" + (dir / "tet.inp").string() +
                              "': 1 of 1 elements are inverted or degenerate (a corner Jacobian <= 0), the first is "
                              "element 1 (1-based, in file order)\nhelp: check the element node order the file was "
                              "written with; morphflow keeps the elements as they are");
  REQUIRE(run.report.outputs.size() == 1);
  CHECK(run.report.outputs[0].status == "written");
  CHECK(run.report.outputs[0].warnings ==
        std::vector<std::string>{"'" + (dir / "out/tet.node").string() +
                                 "': the mesh's node and element sets are not written (the format has no place for "
                                 "them)\nhelp: write a .vtu to keep them"});
  const auto j = nlohmann::json::parse(report_json(run.report));
  CHECK(j.at("inputs").at(0).at("warnings") == nlohmann::json(in.warnings));
  CHECK(j.at("outputs").at(0).at("warnings") == nlohmann::json(run.report.outputs[0].warnings));
  const auto table = report_table(run.report);
  CHECK(table.find("\nwarning: input m: " + in.warnings[0] + "\n") != std::string::npos);
  CHECK(table.find("\nwarning: output o: " + run.report.outputs[0].warnings[0] + "\n") != std::string::npos);
}

TEST_CASE("a node that runs out of memory or asks for an impossible size fails with what happened and the fix", "[run]") {
  Registry reg;
  register_builtin(reg);
  reg.add(NodeSpec<TestIn, TestOut, NoParams>("test.bad_alloc", 1)
              .doc("Test node: memory runs out.")
              .output("out", &TestOut::out, "never produced")
              .run(&bad_alloc_run));
  reg.add(NodeSpec<TestIn, TestOut, NoParams>("test.length_error", 1)
              .doc("Test node: asks for an impossible size.")
              .output("out", &TestOut::out, "never produced")
              .run(&length_error_run));
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n  oom: {type: test.bad_alloc}\n  huge: {type: test.length_error}\n");
  auto pipe = load_pipeline(reg, g);
  Cache cache(dir / "cache");
  RunOptions opt;
  opt.keep_going = true;
  auto report = run_pipeline(reg, pipe, cache, opt);
  const auto& oom = record_of(report, "oom");
  CHECK(status_name(oom.status) == std::string("failed"));
  CHECK(oom.error == "memory ran out");
  CHECK(oom.help ==
        "the node needs more memory than is free: check the sizes of its inputs and params, free memory, or run "
        "fewer nodes at once (--threads 1)");
  const auto& huge = record_of(report, "huge");
  CHECK(huge.error == "a size was impossible (an array larger than memory can address)");
  CHECK(huge.help == "a param or an input asks for an absurd size: check them (a damaged input file is the usual cause)");
}

}  // namespace mf::test
