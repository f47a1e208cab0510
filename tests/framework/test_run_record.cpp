// framework/run_record.cpp: `plan` says what would run and why, from the last run of the same graph.
#include "framework/run_record.h"

#include "test_support.h"

namespace mf::test {

namespace {

std::map<std::string, PlanLine> plan_of(const Registry& registry, const fs::path& graph, const fs::path& cache_dir,
                                        const Overrides& overrides = {}) {
  auto pipe = load_pipeline(registry, graph, overrides);
  Cache cache(cache_dir);
  std::map<std::string, PlanLine> out;
  for (auto& line : plan_pipeline(registry, pipe, cache)) out[line.id] = line;
  return out;
}

const char* kGraph =
    "morphflow: 1\n"
    "inputs:\n  x: {type: scalars, default: x.mfv}\n"
    "nodes:\n"
    "  a: {type: test.count, in: {a: x}, params: {tag: a}}\n"
    "  b: {type: test.count, in: {a: a.out}, params: {tag: b, value: 1}}\n"
    "  c: {type: test.count, in: {a: b.out}, params: {tag: c}}\n"
    "  other: {type: test.count, params: {tag: other}}\n";

}  // namespace

TEST_CASE("plan says every node would run before the first run, and runs nothing", "[run_record]") {
  trace().reset();
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml", kGraph);
  auto plan = plan_of(test_registry(), g, dir / "cache");
  CHECK(plan.at("a").status == "run");
  CHECK(plan.at("a").reason == "never ran for this graph in this cache");
  CHECK(plan.at("other").status == "run");
  CHECK(plan.at("b").status == "maybe");
  CHECK(plan.at("b").reason == "waits for a (skipped if its new output equals the cached one); never ran for this graph in this cache");
  CHECK(trace().total_runs == 0);
}

TEST_CASE("plan after an unchanged run says everything is cached", "[run_record]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml", kGraph);
  run_graph(g, dir / "cache");
  for (const auto& [id, line] : plan_of(test_registry(), g, dir / "cache")) {
    INFO(id << ": " << line.reason);
    CHECK(line.status == "cached");
    CHECK(line.reason.empty());
  }
}

TEST_CASE("plan names a changed param with its old and new value", "[run_record]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml", kGraph);
  run_graph(g, dir / "cache");
  Overrides o;
  o.set = {{"b.value", "2.5"}};
  auto plan = plan_of(test_registry(), g, dir / "cache", o);
  CHECK(plan.at("a").status == "cached");
  CHECK(plan.at("b").status == "run");
  CHECK(plan.at("b").reason == "param 'value' changed: 1 -> 2.5");
  CHECK(plan.at("c").status == "maybe");
  CHECK(plan.at("c").reason == "waits for b (skipped if its new output equals the cached one)");
  CHECK(plan.at("other").status == "cached");
}

TEST_CASE("plan names a changed input file", "[run_record]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml", kGraph);
  run_graph(g, dir / "cache");
  write_value(*scalars_of(2), dir / "x.mfv");
  auto plan = plan_of(test_registry(), g, dir / "cache");
  CHECK(plan.at("a").status == "run");
  CHECK(plan.at("a").reason == "input 'a' changed (graph input 'x' file content)");
  CHECK(plan.at("b").status == "maybe");
  CHECK(plan.at("other").status == "cached");
}

TEST_CASE("plan names a changed node version", "[run_record]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count}\n");
  run_graph(g, dir / "cache");
  Registry v2;
  register_builtin(v2);
  v2.add(count_node(2));
  auto plan = plan_of(v2, g, dir / "cache");
  CHECK(plan.at("a").status == "run");
  CHECK(plan.at("a").reason == "node version changed: 1 -> 2");
}

TEST_CASE("plan explains a missing entry after the cache was cleared", "[run_record]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count}\n");
  run_graph(g, dir / "cache");
  for (const auto& e : Cache(dir / "cache").list()) fs::remove(Cache(dir / "cache").entry_path(e.key));
  auto plan = plan_of(test_registry(), g, dir / "cache");
  CHECK(plan.at("a").status == "run");
  CHECK(plan.at("a").reason == "cache entry missing (cleared or collected)");
}

TEST_CASE("the output stamp of a written file is current until the file changes", "[run_record]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n  a: {type: test.count}\noutputs:\n  r: {from: a.out, path: r.mfv}\n");
  auto run = run_graph(g, dir / "cache");
  Cache cache(dir / "cache");
  auto stamps = load_output_stamps(cache, run.pipeline);
  const auto digest = run.report.outputs.at(0).digest;
  CHECK(output_is_current(stamps, dir / "r.mfv", digest));
  CHECK_FALSE(output_is_current(stamps, dir / "r.mfv", Digest{1, 1}));
  write_file(dir / "r.mfv", "edited by hand");
  CHECK_FALSE(output_is_current(stamps, dir / "r.mfv", digest));
  auto again = run_graph(g, dir / "cache");
  CHECK(again.report.outputs.at(0).status == "written");
  CHECK(read_value("scalars", dir / "r.mfv")->digest() == scalars_of(1)->digest());
}

}  // namespace mf::test
