// A node's cross-param check: at load time on what is known (params bound to upstream values are
// marked unknown), and again with the bound values before the node runs (validate_bound_params).
#include "test_support.h"

namespace mf::test {

namespace {

/// test.range: out.value = hi - lo; its check wants lo < hi and is told which of them are known.
struct RangeParams {
  double lo = 0.0;
  double hi = 1.0;
};
std::atomic<int> g_range_runs{0};
TestOut range_run(const TestIn&, const RangeParams& p, const Context&) {
  ++g_range_runs;
  return {scalars_of(p.hi - p.lo)};
}

const Registry& check_registry() {
  static Registry registry;
  static const bool filled = [] {
    register_builtin(registry);
    register_test_nodes(registry);
    registry.add(NodeSpec<TestIn, TestOut, RangeParams>("test.range", 1)
                     .doc("Test node: the width of [lo, hi].")
                     .output("out", &TestOut::out, "value = hi - lo")
                     .param("lo", &RangeParams::lo, "", any_value(), "lower end")
                     .param("hi", &RangeParams::hi, "", any_value(), "upper end")
                     .check([](const RangeParams& p, const KnownParams<RangeParams>& known) -> std::pair<std::string, std::string> {
                       if (known(&RangeParams::lo) && known(&RangeParams::hi) && !(p.lo < p.hi))
                         return {"lo must be below hi", "make lo smaller than hi"};
                       return {};
                     })
                     .run(&range_run));
    return true;
  }();
  (void)filled;
  return registry;
}

// src gives `value`; r reads hi from it.
fs::path range_graph(const TempDir& dir, double value) {
  return write_yaml(dir, "g.yaml",
                    "morphflow: 1\n"
                    "nodes:\n"
                    "  src: {type: test.count, params: {value: " + param_text(value) + "}}\n"
                    "  r: {type: test.range, params: {lo: 10, hi: {from: src.out, key: value}}}\n");
}

int line_of(const fs::path& file, const std::string& prefix) {
  std::istringstream in(read_file(file));
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.rfind(prefix, 0) == 0) return n;
  return 0;
}

}  // namespace

TEST_CASE("the optimiser's list check runs at load time although noise_sigma is bound", "[graph_check]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n"
                      "  s: {type: test.count, params: {value: 3}}\n"
                      "  opt: {type: denoise.optimise_parameters, in: {noisy: p.image, truth: p.image},\n"
                      "        params: {noise_sigma: {from: s.out, key: value}, lambda0_per_sigma: [0.5]}}\n");
  CHECK(only_error(g).str() == "error: " + g.string() + ":5:3: node 'opt' (denoise.optimise_parameters): "
                               "lambda0_per_sigma must be [lo, hi] with lo < hi\n"
                               "help: e.g. lambda0_per_sigma: [0.03, 3]");
}

TEST_CASE("--set opt.lambda0_per_sigma=0.5 on graphs/mr_denoise.yaml is refused at load time", "[graph_check]") {
  TempDir dir;
  write_value(*make_image(4, 4, 4, [](auto i, auto j, auto k) { return i + j + k; }), dir / "noisy.mfv");
  const fs::path g = fs::path(MF_SOURCE_DIR) / "graphs/mr_denoise.yaml";
  Overrides o;
  o.inputs = {{"noisy", (dir / "noisy.mfv").string()}};
  o.set = {{"opt.lambda0_per_sigma", "0.5"}};
  auto d = only_error(g, o);
  CHECK(d.loc.file == g.string());
  CHECK(d.loc.line == line_of(g, "  opt:"));
  CHECK(d.message == "node 'opt' (denoise.optimise_parameters): lambda0_per_sigma must be [lo, hi] with lo < hi");
  CHECK(d.help == "e.g. lambda0_per_sigma: [0.03, 3]");
}

TEST_CASE("a check on literal params only still refuses them at load time", "[graph_check]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  r: {type: test.range, params: {lo: 5, hi: 1}}\n");
  try {
    load_pipeline(check_registry(), g);
    FAIL("loaded");
  } catch (const GraphError& e) {
    CHECK(std::string(e.what()) == "error: " + g.string() + ":3:3: node 'r' (test.range): lo must be below hi\n"
                                   "help: make lo smaller than hi");
  }
}

TEST_CASE("a check told that a param is bound passes at load time and runs with its value before the node", "[graph_check]") {
  TempDir dir;
  // hi = 5 from upstream: lo = 10 is not below it. At load time hi is unknown (its default, 1, would fail).
  auto pipe = load_pipeline(check_registry(), range_graph(dir, 5));
  Cache cache(dir / "cache");
  g_range_runs = 0;
  auto report = run_pipeline(check_registry(), pipe, cache, {});
  const auto& r = record_of(report, "r");
  CHECK(status_name(r.status) == std::string("failed"));
  CHECK(r.error == "lo must be below hi (bound: hi = 5 from src.out)");
  CHECK(r.help == "make lo smaller than hi");
  CHECK(g_range_runs == 0);
  CHECK_FALSE(report.ok());

  // hi = 20: the check passes and the node runs on the bound value.
  auto fine = load_pipeline(check_registry(), range_graph(dir, 20));
  auto ok = run_pipeline(check_registry(), fine, cache, {});
  INFO(statuses(ok));
  REQUIRE(ok.ok());
  CHECK(g_range_runs == 1);
  CHECK(record_of(ok, "r").numbers.at(0).value == 10);
}

}  // namespace mf::test
