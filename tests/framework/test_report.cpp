// framework/report.cpp: the JSON run report, the terminal table, Graphviz DOT and registry descriptions.
#include "framework/report.h"

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace mf::test {

using nlohmann::json;

namespace {

const char* kGraph =
    "morphflow: 1\n"
    "nodes:\n"
    "  src: {type: test.count, params: {tag: src, value: 2}}\n"
    "  bad: {type: test.fail, in: {a: src.out}}\n"
    "  child: {type: test.count, in: {a: bad.out}}\n"
    "  ok: {type: test.count, in: {a: src.out}, params: {value: 0.5}}\n";

Run keep_going_run(const TempDir& dir) {
  RunOptions o;
  o.keep_going = true;
  return run_graph(write_yaml(dir, "g.yaml", kGraph), dir / "cache", o);
}

json node_json(const json& report, const std::string& id) {
  for (const auto& n : report.at("nodes"))
    if (n.at("id") == id) return n;
  FAIL("no node " << id << " in the report");
  return {};
}

}  // namespace

TEST_CASE("the JSON report has one entry per node with the documented fields", "[report]") {
  TempDir dir;
  auto first = keep_going_run(dir);
  auto second = keep_going_run(dir);
  const json j = json::parse(report_json(second.report));
  CHECK(j.at("graph") == (dir / "g.yaml").string());
  CHECK(j.at("ok") == false);
  CHECK(j.at("cancelled") == false);
  CHECK(j.at("total_seconds").get<double>() >= 0);
  CHECK(j.at("peak_memory_bytes").get<std::uint64_t>() > 0);
  CHECK(j.at("variants") == json::array({"base"}));
  REQUIRE(j.at("nodes").size() == 4);

  const json src = node_json(j, "src");
  CHECK(src.at("type") == "test.count");
  CHECK(src.at("version") == 1);
  CHECK(src.at("status") == "cached");
  CHECK(src.at("seconds").get<double>() >= 0);
  CHECK(src.at("key") == record_of(first.report, "src").key.hex());
  CHECK(src.at("scalars") == json{{"out.value", {{"value", 2.0}, {"unit", ""}}}});
  CHECK(src.at("params") == json{{"value", "2"}, {"tag", "src"}, {"salt", "0"}});
  CHECK(src.at("variants") == json::array({"base"}));

  const json bad = node_json(j, "bad");
  CHECK(bad.at("status") == "failed");
  CHECK(bad.at("error") == "deliberate failure");
  CHECK(bad.at("help") == "this test node always fails");
  CHECK(bad.at("scalars") == json::object());

  const json child = node_json(j, "child");
  CHECK(child.at("status") == "skipped");
  CHECK(child.at("key") == "");
  CHECK(child.at("note") == "upstream 'bad' failed");

  CHECK(node_json(j, "ok").at("status") == "cached");
  CHECK(node_json(json::parse(report_json(first.report)), "ok").at("status") == "ran");
}

TEST_CASE("a report read back gives each node's status", "[report]") {
  TempDir dir;
  auto run = keep_going_run(dir);
  write_text_file(dir / "report.json", report_json(run.report));
  auto statuses = read_report_statuses(dir / "report.json");
  CHECK(statuses == std::map<std::string, std::string>{{"src", "ran"}, {"bad", "failed"}, {"child", "skipped"}, {"ok", "ran"},
                                                       {"src@base", "ran"}, {"bad@base", "failed"},
                                                       {"child@base", "skipped"}, {"ok@base", "ran"}});
  write_file(dir / "junk.json", "{\"no\": 1}");
  CHECK_THROWS_AS(read_report_statuses(dir / "junk.json"), Error);
  CHECK_THROWS_AS(read_report_statuses(dir / "missing.json"), Error);
}

TEST_CASE("the table has one line per node with status and notes", "[report]") {
  TempDir dir;
  auto run = keep_going_run(dir);
  const auto table = report_table(run.report);
  std::istringstream in(table);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() == 6);
  CHECK(lines[0].rfind("node   type        status     seconds  scalars / notes", 0) == 0);
  CHECK(lines[1].rfind("src    test.count  ran      ", 0) == 0);
  CHECK(lines[1].find("out.value=2") != std::string::npos);
  CHECK(lines[2].find("failed") != std::string::npos);
  CHECK(lines[2].find("deliberate failure") != std::string::npos);
  CHECK(lines[3].find("upstream 'bad' failed") != std::string::npos);
  CHECK(lines[5].rfind("total ", 0) == 0);
}

TEST_CASE("DOT colours nodes by status and draws every edge", "[report]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n"
                      "  a: {type: test.count, in: {a: x}}\n"
                      "  b: {type: test.count, in: {a: a.out}}\n"
                      "  c: {type: test.count, in: {a: b.out}, params: {value: {from: a.out, key: value}}}\n"
                      "  d: {type: test.count}\n");
  auto pipe = load_pipeline(test_registry(), g);
  const auto dot = pipeline_dot(pipe, {{"a", "ran"}, {"b", "cached"}, {"c", "failed"}, {"d", "skipped"}});
  CHECK(dot.rfind("digraph morphflow {\n", 0) == 0);
  CHECK(dot.find("  in0 [label=\"x\\n(scalars)\", shape=ellipse, fillcolor=gray90];\n") != std::string::npos);
  CHECK(dot.find("  n0 [label=\"a\\ntest.count\", fillcolor=palegreen];\n") != std::string::npos);
  CHECK(dot.find("  n1 [label=\"b\\ntest.count\", fillcolor=lightblue];\n") != std::string::npos);
  CHECK(dot.find("  n2 [label=\"c\\ntest.count\", fillcolor=salmon];\n") != std::string::npos);
  CHECK(dot.find("  n3 [label=\"d\\ntest.count\", fillcolor=khaki];\n") != std::string::npos);
  CHECK(dot.find("  in0 -> n0 [label=\"a\"];\n") != std::string::npos);
  CHECK(dot.find("  n0 -> n1 [label=\"a\"];\n") != std::string::npos);
  CHECK(dot.find("  n1 -> n2 [label=\"a\"];\n") != std::string::npos);
  CHECK(dot.find("  n0 -> n2 [style=dashed, label=\"value\"];\n") != std::string::npos);
  CHECK(dot.substr(dot.size() - 2) == "}\n");
  const auto plain = pipeline_dot(pipe);
  CHECK(plain.find("fillcolor=palegreen") == std::string::npos);
  CHECK(plain.find("  n0 [label=\"a\\ntest.count\", fillcolor=white];\n") != std::string::npos);
}

TEST_CASE("DOT colours same-id instances of different variants by their own status", "[report]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\nnodes:\n"
                      "  a: {type: test.count, params: {value: 1}}\n"
                      "variants:\n  other: {a: {params: {value: 2}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  REQUIRE(pipe.nodes.size() == 2);
  write_text_file(dir / "report.json",
                  R"({"nodes": [{"id": "a", "status": "ran", "variants": ["base"]},
                                {"id": "a", "status": "failed", "variants": ["other"]}]})");
  const auto dot = pipeline_dot(pipe, read_report_statuses(dir / "report.json"));
  CHECK(dot.find("  n0 [label=\"a\\ntest.count\\n[base]\", fillcolor=palegreen];\n") != std::string::npos);
  CHECK(dot.find("  n1 [label=\"a\\ntest.count\\n[other]\", fillcolor=salmon];\n") != std::string::npos);
}

TEST_CASE("a node description lists ports and params with defaults, units and ranges", "[report]") {
  const auto text = describe_node(*test_registry().find("test.count"));
  CHECK(text.rfind("test.count (version 1)\n  Test node: adds its inputs' values to `value` and counts its runs.\n", 0) == 0);
  CHECK(text.find("inputs:\n  a: scalars (optional) - first addend\n  b: scalars (optional) - second addend\n") != std::string::npos);
  CHECK(text.find("outputs:\n  out: scalars - value = value + a.value + b.value\n") != std::string::npos);
  CHECK(text.find("  value: float = 1, range [-1000, 1000] - added to the inputs\n") != std::string::npos);
  CHECK(text.find("  salt: int = 0, range [0, 100] - changes the key, not the output\n") != std::string::npos);
  const auto smooth = describe_node(*test_registry().find("image.smooth"));
  CHECK(smooth.find("  sigma_mm: float = 1 mm, range [0, 100] - Gaussian standard deviation; 0 copies the input\n") !=
        std::string::npos);
  const auto arith = describe_node(*test_registry().find("image.arith"));
  CHECK(arith.find("  op: enum = subtract, range add|subtract|multiply|divide|abs_diff|min|max - the operation\n") !=
        std::string::npos);
}

TEST_CASE("the registry listing has one line per node type", "[report]") {
  const auto text = describe_registry(test_registry());
  CHECK(std::count(text.begin(), text.end(), '\n') == static_cast<long>(test_registry().nodes().size()));
  CHECK(text.find("test.count") != std::string::npos);
  CHECK(text.find("image.smooth  ") != std::string::npos);
}

TEST_CASE("a summary ends at the first sentence end, not at a period inside parentheses or an abbreviation", "[report]") {
  CHECK(first_sentence("dI/dt = div(g grad I) (Catte et al. 1992; thesis eq. 3.5) with decay. Second sentence.") ==
        "dI/dt = div(g grad I) (Catte et al. 1992; thesis eq. 3.5) with decay.");
  CHECK(first_sentence("Non-local means (Buades et al. 2005). Unbiased for Rician noise.") == "Non-local means (Buades et al. 2005).");
  CHECK(first_sentence("Estimates sigma, e.g. from the background. Then refines it.") ==
        "Estimates sigma, e.g. from the background.");
  CHECK(first_sentence("One sentence only.") == "One sentence only.");
  CHECK(first_sentence("No period at all") == "No period at all");
  CHECK(first_sentence("Version 2.5 is used. More.") == "Version 2.5 is used.");
  CHECK(first_sentence("An unclosed (paren. Still going.") == "An unclosed (paren. Still going.");
  CHECK(first_sentence("") == "");
}

TEST_CASE("the registry listing shows each node's whole first sentence", "[report]") {
  Registry reg;
  register_builtin(reg);
  reg.add(NodeSpec<TestIn, TestOut, CountParams>("test.cited", 1)
              .doc("Diffusion regularised by a Gaussian (Catte et al. 1992; thesis eq. 3.5) with a decaying lambda. "
                   "The rest of the doc.")
              .output("out", &TestOut::out, "the result")
              .run(&count_run));
  const auto text = describe_registry(reg);
  const auto at = text.find("\ntest.cited ");
  REQUIRE(at != std::string::npos);
  const auto line = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
  CHECK_THAT(line, Catch::EndsWith(" Diffusion regularised by a Gaussian (Catte et al. 1992; thesis eq. 3.5) with a "
                                   "decaying lambda."));
}

TEST_CASE("the registry JSON exports types, ports and params", "[report]") {
  const json j = json::parse(registry_json(test_registry()));
  CHECK(j.at("types").contains("image"));
  const json& read = j.at("types").at("scalars").at("read");
  CHECK(std::count(read.begin(), read.end(), ".mfv") == 1);
  const json& node = j.at("nodes").at("test.count");
  CHECK(node.at("version") == 1);
  CHECK(node.at("inputs").at(0) == json{{"name", "a"}, {"type", "scalars"}, {"required", false}, {"doc", "first addend"}});
  CHECK(node.at("params").at(0) == json{{"name", "value"}, {"kind", "float"}, {"default", "1"}, {"unit", ""},
                                        {"doc", "added to the inputs"}, {"min", -1000.0}, {"max", 1000.0}});
  CHECK(j.at("nodes").at("image.arith").at("params").at(0).at("choices").size() == 7);
}

namespace {

// A report of three variants sharing node `pre` (constant scalars) and differing in `score`.
RunReport three_variant_report() {
  RunReport r;
  r.variants = {"base", "smooth", "sharp"};
  r.better = {{"psnr", "higher"}, {"score.metrics.mse", "lower"}};
  NodeRecord pre;
  pre.id = "pre";
  pre.variants = r.variants;
  pre.numbers = {{"out.sigma", 12.345678901234567, ""}, {"out.voxels", 262144, ""}};
  r.nodes.push_back(pre);
  const double psnr[] = {31.234567, 33.98765, 29.5}, mse[] = {0.00123456, 0.002, 0.000987654321}, ssim[] = {0.9, 0.91, 0.9};
  for (int v = 0; v < 3; ++v) {
    NodeRecord n;
    n.id = "score";
    n.variants = {r.variants[v]};
    n.numbers = {{"metrics.psnr", psnr[v], "dB"}, {"metrics.mse", mse[v], ""}, {"metrics.ssim", ssim[v], ""}};
    r.nodes.push_back(n);
  }
  return r;
}

}  // namespace

TEST_CASE("the variant comparison shows the constant scalars once and the differing ones to 4 digits with the best in bold", "[report][variants]") {
  const auto md = comparison_markdown(three_variant_report());
  CHECK(md ==
        "Same in all 3 variants: pre.out.sigma = 12.35, pre.out.voxels = 262144\n\n"
        "| variant | score.metrics.psnr | score.metrics.mse | score.metrics.ssim |\n"
        "|---|---:|---:|---:|\n"
        "| base | 31.23 | 0.001235 | 0.9 |\n"
        "| smooth | **33.99** | 0.002 | 0.91 |\n"
        "| sharp | 29.5 | **0.0009877** | 0.9 |\n"
        "\n**Bold**: best per column (higher psnr, lower mse is better).\n");
}

TEST_CASE("the variant comparison CSV keeps every scalar at full precision", "[report][variants]") {
  const auto csv = comparison_csv(three_variant_report());
  CHECK(csv ==
        "variant,pre.out.sigma,pre.out.voxels,score.metrics.psnr,score.metrics.mse,score.metrics.ssim\n"
        "base,12.345678901234567,262144,31.234567,0.00123456,0.9\n"
        "smooth,12.345678901234567,262144,33.98765,0.002,0.91\n"
        "sharp,12.345678901234567,262144,29.5,0.000987654321,0.9\n");
}

TEST_CASE("tied best values are all marked and a scalar missing in one variant counts as differing", "[report][variants]") {
  auto r = three_variant_report();
  r.better = {{"ssim", "higher"}};
  NodeRecord only;
  only.id = "extra";
  only.variants = {"sharp"};
  only.numbers = {{"out.n", 3, ""}};
  r.nodes.push_back(only);
  const auto c = compare_variants(r);
  CHECK(c.constant == std::vector<std::string>{"pre.out.sigma", "pre.out.voxels"});
  CHECK(c.varying == std::vector<std::string>{"score.metrics.psnr", "score.metrics.mse", "score.metrics.ssim", "extra.out.n"});
  CHECK(c.best.at("score.metrics.ssim") == std::vector<std::string>{"smooth"});
  r.nodes[1].numbers[2].value = 0.91;  // base now ties smooth
  CHECK(compare_variants(r).best.at("score.metrics.ssim") == std::vector<std::string>{"base", "smooth"});
  CHECK(comparison_markdown(r).find("| sharp | 29.5 | 0.0009877 | 0.9 | 3 |") != std::string::npos);
}

TEST_CASE("numbers print to 4 significant digits and whole numbers in full", "[report]") {
  CHECK(significant(3.14159265) == "3.142");
  CHECK(significant(-0.000123456) == "-0.0001235");
  CHECK(significant(1234567.8) == "1.235e+06");
  CHECK(significant(262144) == "262144");
  CHECK(significant(-7) == "-7");
  CHECK(significant(std::nan("")) == "nan");
}

TEST_CASE("a graph's 'better:' reaches the report and a wrong direction is refused", "[report][variants]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, params: {value: 1}}\n"
                      "variants:\n"
                      "  two: {a: {params: {value: 2}}}\n"
                      "better: {value: higher}\n");
  auto run = run_graph(g, dir / "cache");
  CHECK(run.report.better == std::map<std::string, std::string>{{"value", "higher"}});
  CHECK(comparison_markdown(run.report).find("| two | **2** |") != std::string::npos);
  CHECK(json::parse(report_json(run.report)).at("better").at("value") == "higher");
  auto bad = write_yaml(dir, "bad.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count}\nbetter: {value: up}\n");
  const auto d = only_error(bad);
  CHECK(d.message == "'better' of 'value' is 'up'");
  CHECK(d.help == "write higher or lower");
}

}  // namespace mf::test
