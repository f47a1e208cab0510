// Optional graph inputs (`optional: true`): absent without a file, they leave the optional ports they feed
// unconnected; anything that needs them is a positioned error.
#include "test_support.h"

namespace mf::test {

namespace {

// test.count adds its optional inputs a and b to `value`.
const char* kOptionalGraph =
    "morphflow: 1\n"
    "inputs:\n"
    "  extra: {type: scalars, optional: true, doc: added when given}\n"
    "nodes:\n"
    "  base: {type: test.count, params: {value: 1}}\n"
    "  sum: {type: test.count, in: {a: base.out, b: extra}, params: {value: 10}}\n";

}  // namespace

TEST_CASE("an optional graph input without a file leaves its optional port unconnected", "[graph_load][optional]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kOptionalGraph);
  auto pipe = load_pipeline(test_registry(), g);
  CHECK(pipe.inputs.empty());
  const int sum = pipe.find("sum", "base");
  REQUIRE(sum >= 0);
  CHECK(pipe.nodes[sum].inputs[1].kind == Source::Kind::None);

  TempDir cache;
  auto run = run_graph(g, cache.path());
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  CHECK(record_of(run.report, "sum").numbers.at(0).value == 11);

  SECTION("given a file, the input is connected and read") {
    write_value(*scalars_of(100), dir / "extra.mfv");
    Overrides o;
    o.inputs["extra"] = (dir / "extra.mfv").string();
    auto given = load_pipeline(test_registry(), g, o);
    REQUIRE(given.inputs.size() == 1);
    CHECK(given.nodes[given.find("sum", "base")].inputs[1].kind == Source::Kind::GraphInput);
    auto with = run_graph(g, cache.path(), {}, o);
    REQUIRE(with.report.ok());
    CHECK(record_of(with.report, "sum").numbers.at(0).value == 111);
  }
}

TEST_CASE("an optional input with a default uses the default", "[graph_load][optional]") {
  TempDir dir;
  write_value(*scalars_of(7), dir / "seven.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  extra: {type: scalars, optional: true, default: seven.mfv}\n"
                      "nodes:\n  sum: {type: test.count, in: {b: extra}, params: {value: 1}}\n");
  TempDir cache;
  auto run = run_graph(g, cache.path());
  REQUIRE(run.report.ok());
  CHECK(record_of(run.report, "sum").numbers.at(0).value == 8);
}

TEST_CASE("an absent optional input cannot feed a required port, an output or a param", "[graph_load][optional]") {
  TempDir dir;
  auto required = write_yaml(dir, "required.yaml",
                             "morphflow: 1\n"
                             "inputs:\n  img: {type: image, optional: true}\n"
                             "nodes:\n  s: {type: image.smooth, in: {image: img}}\n");
  CHECK(only_error(required).str() ==
        "error: " + where(required, 5, 39) +
            ": required input 'image' of node 's' (image.smooth) is fed by optional graph input 'img', which has no file in this run\n"
            "help: pass --input img=PATH, or give the input a 'default:'");

  auto output = write_yaml(dir, "output.yaml",
                           std::string(kOptionalGraph) + "outputs:\n  echo: {from: extra, path: echo.mfv}\n");
  CHECK(only_error(output).str() == "error: " + where(output, 8, 16) +
                                        ": output 'echo' comes from optional input 'extra', which has no file in this run\n"
                                        "help: pass --input extra=PATH, or take the output from a node");

  auto param = write_yaml(dir, "param.yaml",
                          "morphflow: 1\n"
                          "inputs:\n  extra: {type: scalars, optional: true}\n"
                          "nodes:\n  sum: {type: test.count, params: {value: {from: extra}}}\n");
  CHECK(only_error(param).message == "param 'value' is bound to a graph input");

  auto mistyped = write_yaml(dir, "mistyped.yaml",
                             "morphflow: 1\n"
                             "inputs:\n  mask: {type: mesh, optional: true}\n"
                             "nodes:\n  sum: {type: test.count, in: {b: mask}}\n");
  CHECK(only_error(mistyped).message == "type mismatch: input 'b' of node 'sum' (test.count) takes scalars but 'mask' is mesh");

  auto bad_flag = write_yaml(dir, "flag.yaml", "morphflow: 1\ninputs:\n  extra: {type: scalars, optional: maybe}\n");
  CHECK(only_error(bad_flag).str() == "error: " + where(bad_flag, 3, 36) +
                                          ": 'optional' of input 'extra' must be true or false, not 'maybe'\n"
                                          "help: write optional: true for an input a run may leave out");
}

TEST_CASE("optional inputs pass through subgraph nodes", "[graph_load][optional]") {
  TempDir dir;
  write_yaml(dir, "sub.yaml",
             "morphflow: 1\n"
             "inputs:\n  x: {type: scalars}\n  extra: {type: scalars, optional: true}\n"
             "nodes:\n  inner: {type: test.count, in: {a: x, b: extra}, params: {value: 1}}\n"
             "outputs:\n  y: {from: inner.out}\n");
  write_value(*scalars_of(1000), dir / "extra.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  extra: {type: scalars, optional: true}\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {value: 100}}\n"
                      "  left_out: {graph: sub.yaml, in: {x: src.out}}\n"
                      "  passed: {graph: sub.yaml, in: {x: src.out, extra: extra}}\n");
  TempDir cache;
  auto run = run_graph(g, cache.path());
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  CHECK(record_of(run.report, "left_out/inner").numbers.at(0).value == 101);
  CHECK(record_of(run.report, "passed/inner").numbers.at(0).value == 101);

  Overrides o;
  o.inputs["extra"] = (dir / "extra.mfv").string();
  auto with = run_graph(g, cache.path(), {}, o);
  REQUIRE(with.report.ok());
  CHECK(record_of(with.report, "left_out/inner").numbers.at(0).value == 101);
  CHECK(record_of(with.report, "passed/inner").numbers.at(0).value == 1101);

  SECTION("a required subgraph input fed by an absent one is an error") {
    auto strict = write_yaml(dir, "strict.yaml",
                             "morphflow: 1\n"
                             "inputs:\n  extra: {type: scalars, optional: true}\n"
                             "nodes:\n  s: {graph: sub.yaml, in: {x: extra}}\n");
    CHECK(only_error(strict).str() == "error: " + where(strict, 5, 32) +
                                          ": input 'x' of subgraph node 's' is fed by optional graph input 'extra', which has no file in this run\n"
                                          "help: pass --input extra=PATH, or mark 'x' optional in sub.yaml");
  }
}

}  // namespace mf::test
