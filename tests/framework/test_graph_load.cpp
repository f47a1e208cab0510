// framework/graph_load.cpp: every validation error (message and line:column), all problems at once,
// command-line overrides, param bindings, subgraph nodes, variants and sweeps.
#include "test_support.h"

namespace mf::test {

namespace {

// A graph header with a tiny phantom `p` (no input files needed) that later lines can use.
const char* kHead =
    "morphflow: 1\n"
    "nodes:\n"
    "  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n";


std::vector<std::string> lines_of(const std::vector<Diagnostic>& diags) {
  std::vector<std::string> out;
  for (const auto& d : diags) out.push_back(d.str());
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

}  // namespace

TEST_CASE("an unknown node type is reported with the nearest type name", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  s: {type: image.smoth, in: {image: p.image}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 13) + ": unknown node type 'image.smoth'\n"
                               "help: did you mean 'image.smooth'?");
}

TEST_CASE("an unknown node type with no near name points to the node list", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  s: {type: vendor.proprietary_segmenter}\n");
  CHECK(only_error(g).help == "run `morphflow nodes` to list the node types");
}

TEST_CASE("an unknown input port is reported at the port name with the nearest port", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  s: {type: image.smooth, in: {imgae: p.image}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 32) + ": node 's' (image.smooth) has no input port 'imgae'\n"
                               "help: did you mean 'image'?");
}

TEST_CASE("an unknown output port is reported with the nearest output", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  s: {type: image.smooth, in: {image: p.imag}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 39) + ": node 'p' has no output 'imag'\n"
                               "help: did you mean 'image'?");
}

TEST_CASE("an unknown param is reported at the param name with the nearest param", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      std::string(kHead) + "  s: {type: image.smooth, in: {image: p.image}, params: {sigma: 2}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 58) + ": node 's' (image.smooth) has no param 'sigma'\n"
                               "help: did you mean 'sigma_mm'?");
}

TEST_CASE("a type mismatch names both types and the source", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      std::string(kHead) +
                          "  st: {type: image.stats, in: {image: p.image}}\n"
                          "  s: {type: image.smooth, in: {image: st.stats}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 5, 39) +
                                   ": type mismatch: input 'image' of node 's' (image.smooth) takes image but 'st.stats' is scalars\n"
                                   "help: connect an output of type image");
}

TEST_CASE("a missing required input is reported at the node", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  s: {type: image.smooth, params: {sigma_mm: 2}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 3) + ": required input 'image' of node 's' (image.smooth) is not connected\n"
                               "help: add it under 'in:', e.g. in: {image: SOURCE}");
}

TEST_CASE("a missing optional input is fine", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  st: {type: image.stats, in: {image: p.image}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  REQUIRE(pipe.nodes.size() == 2);
  CHECK(pipe.nodes[1].inputs[1].kind == Source::Kind::None);
}

TEST_CASE("a cycle is printed node by node", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  t: {type: test.count, in: {a: a.out}}\n"
                      "  a: {type: test.count, in: {a: b.out}}\n"
                      "  b: {type: test.count, in: {a: c.out}}\n"
                      "  c: {type: test.count, in: {a: a.out}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 3) + ": cycle: a -> b -> c -> a\n"
                               "help: a node cannot depend on its own output; break the loop");
}

TEST_CASE("a node reading its own output is a cycle of one", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, in: {a: a.out}}\n");
  CHECK(only_error(g).message == "cycle: a -> a");
}

TEST_CASE("a param out of range names the bound, the unit and the doc", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      std::string(kHead) + "  s: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: -1}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 68) + ": param 'sigma_mm' of node 's' (image.smooth) = -1 is below 0\n"
                               "help: in mm: Gaussian standard deviation; 0 copies the input");
}

TEST_CASE("a list param with an element out of range is refused", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [4, 0, 4]}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 3, 43) +
                                   ": param 'dims' of node 'p' (image.phantom) = [4, 0, 4] has an element that is below 1\n"
                                   "help: in vox: voxels along x, y, z");
}

TEST_CASE("a param of the wrong type says what it takes", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      std::string(kHead) + "  s: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: wide}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 4, 68) + ": param 'sigma_mm' of node 's' (image.smooth): 'wide' is not a number\n"
                               "help: it takes a float");
}

TEST_CASE("an enum param outside its choices lists them", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", std::string(kHead) + "  d: {type: image.arith, in: {a: p.image}, params: {op: pow}}\n");
  CHECK(only_error(g).message ==
        "param 'op' of node 'd' (image.arith) = pow is not one of add, subtract, multiply, divide, abs_diff, min, max");
}

TEST_CASE("a node's own cross-param check runs at load time", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [4, 4]}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 3, 3) + ": node 'p' (image.phantom): dims must have three values\n"
                               "help: e.g. dims: [64, 64, 64]");
}

TEST_CASE("a missing input file is reported at its path", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  img: {type: image, default: data/missing.mfv}\n"
                      "nodes:\n"
                      "  s: {type: image.smooth, in: {image: img}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 3, 31) + ": input file of 'img' does not exist: " +
                                   (dir / "data/missing.mfv").string() + "\nhelp: check the path, or pass --input img=PATH");
}

TEST_CASE("a path the system refuses (a name over 255 bytes) is a positioned error, not a crash", "[graph_load]") {
  TempDir dir;
  const std::string longname(300, 'x');
  auto in = write_yaml(dir, "in.yaml",
                       "morphflow: 1\n"
                       "inputs:\n"
                       "  img: {type: image, default: " + longname + ".mfv}\n"
                       "nodes:\n"
                       "  s: {type: image.smooth, in: {image: img}}\n");
  CHECK(only_error(in).str() == "error: " + where(in, 3, 31) + ": input path of 'img' cannot be used: File name too long: " +
                                    (dir / (longname + ".mfv")).string() + "\nhelp: check the path, or pass --input img=PATH");
  auto out = write_yaml(dir, "out.yaml",
                        std::string(kHead) + "outputs:\n  img: {from: p.image, path: " + longname + ".mfv}\n");
  CHECK(only_error(out).str() == "error: " + where(out, 5, 30) + ": output path of 'img' cannot be used: File name too long: " +
                                     (dir / (longname + ".mfv")).string() + "\nhelp: give a shorter or valid path, or pass --output img=PATH");
}

TEST_CASE("an input without a file and one of an unknown type are reported", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  img: {type: image}\n"
                      "  other: {type: imag, default: x.mfv}\n");
  auto diags = lines_of(load_errors(g));
  INFO(joined(diags));
  REQUIRE(diags.size() == 2);
  CHECK(diags[0] == "error: " + where(g, 3, 3) + ": graph input 'img' has no file\nhelp: pass --input img=PATH or give it a 'default:'");
  CHECK(diags[1] == "error: " + where(g, 4, 3) + ": input 'other' has unknown type 'imag'\nhelp: did you mean 'image'?");
}

TEST_CASE("an unknown source is reported with the nearest name", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  phantom: {type: image.phantom, params: {dims: [4, 4, 4]}}\n"
                      "  s: {type: image.smooth, in: {image: phantm.image}}\n"
                      "  t: {type: image.smooth, in: {image: phantom}}\n"
                      "  u: {type: image.smooth, in: {image: fixed}}\n");
  auto diags = lines_of(load_errors(g));
  INFO(joined(diags));
  REQUIRE(diags.size() == 3);
  CHECK(diags[0] == "error: " + where(g, 4, 39) + ": unknown node 'phantm' in source 'phantm.image'\nhelp: did you mean 'phantom'?");
  CHECK(diags[1] == "error: " + where(g, 5, 39) + ": 'phantom' is a node, not a graph input\nhelp: name one of its outputs: 'phantom.PORT'");
  CHECK(diags[2] == "error: " + where(g, 6, 39) +
                        ": unknown graph input 'fixed'\nhelp: declare it under 'inputs', or write node.port for a node's output");
}

TEST_CASE("an output without a writer for its extension is refused", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      std::string(kHead) + "outputs:\n  img: {from: p.image, path: out/img.unknown_ext}\n");
  auto d = only_error(g);
  CHECK(d.loc.line == 5);
  CHECK(d.message == "no writer for image files like 'img.unknown_ext'");
}

TEST_CASE("every problem in a file is reported at once", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  img: {type: image, default: missing.mfv}\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [4, 4, 4], seed: x}}\n"
                      "  s: {type: image.smoth, in: {image: p.image}}\n"
                      "  t: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: 500}}\n"
                      "  u: {type: image.stats, in: {imag: p.image}}\n"
                      "  a: {type: test.count, in: {a: b.out}}\n"
                      "  b: {type: test.count, in: {a: a.out}}\n");
  auto diags = load_errors(g);
  std::vector<std::string> got;
  for (const auto& d : diags) got.push_back(std::to_string(d.loc.line) + ":" + std::to_string(d.loc.column) + " " + d.message);
  const std::vector<std::string> expected{
      "3:31 input file of 'img' does not exist: " + (dir / "missing.mfv").string(),
      "5:60 param 'seed' of node 'p' (image.phantom): 'x' is not a whole number",
      "6:13 unknown node type 'image.smoth'",
      "7:68 param 'sigma_mm' of node 't' (image.smooth) = 500 is above 100",
      "8:31 node 'u' (image.stats) has no input port 'imag'",
      "9:3 cycle: a -> b -> a",
  };
  CHECK(got == expected);
}

TEST_CASE("errors in several variants are reported once", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, params: {value: 1, tga: x}}\n"
                      "variants:\n"
                      "  one: {a: {params: {value: 2}}}\n"
                      "  two: {a: {params: {value: 3}}}\n");
  CHECK(only_error(g).message == "node 'a' (test.count) has no param 'tga'");
}

TEST_CASE("--set overrides a param and is validated like the file", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a: {type: test.count, params: {value: 1}}\n");
  Overrides ok;
  ok.set = {{"a.value", "2.5"}};
  auto pipe = load_pipeline(test_registry(), g, ok);
  CHECK(std::get<double>(pipe.nodes[0].params[0].literal) == 2.5);

  Overrides bad;
  bad.set = {{"a.value", "5000"}, {"unrelated.value", "1"}};
  auto diags = lines_of(load_errors(g, bad));
  INFO(joined(diags));
  REQUIRE(diags.size() == 2);
  CHECK(diags[0] == "error: command line: --set unrelated.value: no node 'unrelated'\nhelp: write --set NODE.PARAM=VALUE");
  CHECK(diags[1] == "error: --set a.value: param 'value' of node 'a' (test.count) = 5000 is above 1000\nhelp: added to the inputs");
}

TEST_CASE("--input replaces an input's file and --output an output's path", "[graph_load]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  write_value(*scalars_of(2), dir / "y.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n  a: {type: test.count, in: {a: x}}\n"
                      "outputs:\n  sum: {from: a.out, path: sum.mfv}\n");
  Overrides o;
  o.inputs = {{"x", (dir / "y.mfv").string()}};
  o.outputs = {{"sum", (dir / "elsewhere/s.mfv").string()}};
  auto pipe = load_pipeline(test_registry(), g, o);
  REQUIRE(pipe.inputs.size() == 1);
  CHECK(pipe.inputs[0].path == dir / "y.mfv");
  REQUIRE(pipe.outputs.size() == 1);
  CHECK(pipe.outputs[0].path == dir / "elsewhere/s.mfv");

  Overrides bad;
  bad.inputs = {{"x", (dir / "none.mfv").string()}, {"z", "x.mfv"}};
  bad.outputs = {{"total", "t.mfv"}};
  auto diags = lines_of(load_errors(g, bad));
  INFO(joined(diags));
  REQUIRE(diags.size() == 3);
  CHECK(diags[0] == "error: --input x: input file of 'x' does not exist: " + (dir / "none.mfv").string() +
                        "\nhelp: check the path, or pass --input x=PATH");
  CHECK(diags[1] == "error: command line: --input z: the graph has no input 'z'\nhelp: see the graph's 'inputs'");
  CHECK(diags[2] == "error: command line: --output total: the graph has no output 'total'\nhelp: see the graph's 'outputs'");
}

TEST_CASE("a param can be bound to a number of an upstream output", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {value: 4}}\n"
                      "  use: {type: test.count, params: {value: {from: src.out, key: value}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  REQUIRE(pipe.nodes.size() == 2);
  const auto& slot = pipe.nodes[1].params[0];
  CHECK(slot.bound);
  CHECK(slot.key == "value");
  CHECK(slot.from == Source{Source::Kind::NodeOutput, 0, 0});
}

TEST_CASE("bindings to a string param, to a graph input or without 'from' are refused", "[graph_load]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  a: {type: test.count, params: {tag: {from: src.out}}}\n"
                      "  b: {type: test.count, params: {value: {from: x}}}\n"
                      "  c: {type: test.count, params: {value: {key: value}}}\n");
  auto diags = lines_of(load_errors(g));
  INFO(joined(diags));
  REQUIRE(diags.size() == 3);
  // The parser's finding comes first, then the loader's.
  CHECK(diags[0] == "error: " + where(g, 8, 41) +
                        ": the binding of param 'value' has no 'from'\n"
                        "help: write {from: node.port, key: name} to take a number from an upstream scalars output");
  CHECK(diags[1] == "error: " + where(g, 6, 39) +
                        ": param 'tag' of node 'a' (test.count) is a string and cannot be bound\n"
                        "help: only number and bool params can take a value from an upstream output");
  CHECK(diags[2] == "error: " + where(g, 7, 41) +
                        ": param 'value' is bound to a graph input\nhelp: bind it to a node's scalars output: {from: node.port}");
}

TEST_CASE("a subgraph node exposes the subgraph's inputs and outputs as ports", "[graph_load]") {
  TempDir dir;
  write_yaml(dir, "sub.yaml",
             "morphflow: 1\n"
             "inputs:\n  x: {type: scalars}\n"
             "nodes:\n"
             "  inner: {type: test.count, in: {a: x}, params: {value: 1}}\n"
             "  second: {type: test.count, in: {a: inner.out}, params: {value: 10}}\n"
             "outputs:\n  y: {from: second.out}\n");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {value: 100}}\n"
                      "  sub: {graph: sub.yaml, in: {x: src.out}, params: {inner.value: 5}}\n"
                      "  use: {type: test.count, in: {a: sub.y}, params: {value: 0}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  std::vector<std::string> ids;
  for (const auto& n : pipe.nodes) ids.push_back(n.id);
  CHECK(ids == std::vector<std::string>{"src", "sub/inner", "sub/second", "use"});
  const int inner = pipe.find("sub/inner", "base");
  REQUIRE(inner >= 0);
  CHECK(std::get<double>(pipe.nodes[inner].params[0].literal) == 5);
  CHECK(pipe.nodes[inner].inputs[0] == Source{Source::Kind::NodeOutput, pipe.find("src", "base"), 0});
  CHECK(pipe.nodes[pipe.find("use", "base")].inputs[0] == Source{Source::Kind::NodeOutput, pipe.find("sub/second", "base"), 0});

  TempDir cache;
  auto run = run_graph(g, cache.path());
  INFO(statuses(run.report));
  REQUIRE(run.report.ok());
  CHECK(record_of(run.report, "use").numbers.at(0).value == 115);
}

TEST_CASE("subgraph mistakes are reported in the parent file", "[graph_load]") {
  TempDir dir;
  write_yaml(dir, "sub.yaml",
             "morphflow: 1\n"
             "inputs:\n  x: {type: scalars}\n"
             "nodes:\n  inner: {type: test.count, in: {a: x}}\n"
             "outputs:\n  y: {from: inner.out}\n");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n"
                      "  a: {graph: sub.yaml, in: {z: p.image}}\n"
                      "  b: {graph: sub.yaml, in: {x: p.image}}\n"
                      "  c: {graph: sub.yaml, params: {nner.value: 2}}\n");
  auto diags = lines_of(load_errors(g));
  INFO(joined(diags));
  REQUIRE(diags.size() == 4);
  CHECK(diags[0] == "error: " + where(g, 4, 29) + ": subgraph 'sub.yaml' has no input 'z'\nhelp: did you mean 'x'?");
  CHECK(diags[1] == "error: " + where(g, 5, 32) +
                        ": type mismatch: input 'x' of subgraph node 'b' takes scalars but 'p.image' is image\n"
                        "help: connect an output of type scalars");
  CHECK(diags[2] == "error: " + where(g, 6, 3) + ": input 'x' of subgraph node 'c' is not connected\n"
                        "help: add it under 'in:' (its type is scalars)");
  CHECK(diags[3] == "error: " + where(g, 6, 33) + ": param 'nner.value' of subgraph node 'c' names no node of 'sub.yaml'\n"
                        "help: write NODE.PARAM; its nodes are: inner");
}

TEST_CASE("a subgraph that includes itself is refused", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  me: {graph: g.yaml}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 3, 15) + ": graph 'g.yaml' includes itself\n"
                               "help: a subgraph cannot contain its own file");
}

TEST_CASE("variants share their common upstream instances", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count, params: {value: 1}}\n"
                      "  mid: {type: test.count, in: {a: src.out}, params: {value: 1}}\n"
                      "  leaf: {type: test.count, in: {a: mid.out}}\n"
                      "variants:\n"
                      "  two: {mid: {params: {value: 2}}}\n"
                      "  three: {mid: {params: {value: 3}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  CHECK(pipe.variants == std::vector<std::string>{"base", "two", "three"});
  std::map<std::string, int> instances;
  for (const auto& n : pipe.nodes) ++instances[n.id];
  CHECK(instances == std::map<std::string, int>{{"src", 1}, {"mid", 3}, {"leaf", 3}});
  CHECK(pipe.nodes[pipe.find("src", "base")].variants == std::vector<std::string>{"base", "two", "three"});
}

TEST_CASE("a variant may swap a node's type", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  f: {type: test.count, in: {a: src.out}, params: {value: 2}}\n"
                      "variants:\n"
                      "  slow: {f: {type: test.sleep, params: {ms: 1}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  const auto& base = pipe.nodes[pipe.find("f", "base")];
  const auto& slow = pipe.nodes[pipe.find("f", "slow")];
  CHECK(base.type->id == "test.count");
  CHECK(slow.type->id == "test.sleep");
  CHECK(slow.inputs[0] == base.inputs[0]);
  CHECK(std::get<std::int64_t>(slow.params[0].literal) == 1);
  CHECK(pipe.find("src", "slow") == pipe.find("src", "base"));
}

TEST_CASE("variant mistakes are reported", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  mid: {type: test.count}\n"
                      "variants:\n"
                      "  base: {mid: {params: {value: 2}}}\n"
                      "  other: {mdi: {params: {value: 2}}}\n");
  auto diags = lines_of(load_errors(g));
  INFO(joined(diags));
  REQUIRE(diags.size() == 2);
  CHECK(diags[0] == "error: " + where(g, 5, 3) + ": 'base' is the name of the graph as written\nhelp: pick another variant name");
  CHECK(diags[1] == "error: " + where(g, 6, 11) + ": variant 'other' changes unknown node 'mdi'\nhelp: did you mean 'mid'?");
}

TEST_CASE("a sweep expands a param into one variant per value", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  mid: {type: test.count, in: {a: src.out}}\n"
                      "variants:\n"
                      "  salted: {src: {params: {salt: 1}}}\n");
  Overrides o;
  o.sweeps = {{"mid.value", "1,2,3"}};
  auto pipe = load_pipeline(test_registry(), g, o);
  CHECK(pipe.variants == std::vector<std::string>{"mid.value=1", "mid.value=2", "mid.value=3", "salted,mid.value=1",
                                                  "salted,mid.value=2", "salted,mid.value=3"});
  std::map<std::string, int> instances;
  for (const auto& n : pipe.nodes) ++instances[n.id];
  CHECK(instances == std::map<std::string, int>{{"src", 2}, {"mid", 6}});

  Overrides bad;
  bad.sweeps = {{"mid", "1,2"}};
  CHECK(only_error(g, bad).str() == "error: command line: --sweep mid=1,2 is malformed\nhelp: write --sweep NODE.PARAM=V1,V2,...");
  Overrides out_of_range;
  out_of_range.sweeps = {{"mid.value", "1,5000"}};
  CHECK(only_error(g, out_of_range).message == "param 'value' of node 'mid' (test.count) = 5000 is above 1000");
}

TEST_CASE("outputs of a graph with variants go to one folder per variant", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  a: {type: test.count}\n"
                      "outputs:\n  r: {from: a.out, path: out/r.mfv}\n"
                      "variants:\n  two: {a: {params: {value: 2}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  REQUIRE(pipe.outputs.size() == 2);
  CHECK(pipe.outputs[0].path == dir / "out/base/r.mfv");
  CHECK(pipe.outputs[1].path == dir / "out/two/r.mfv");
}

TEST_CASE("a graph input of the wrong type is a type mismatch", "[graph_load]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  x: {type: scalars, default: x.mfv}\n"
                      "nodes:\n  s: {type: image.smooth, in: {image: x}}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 5, 39) +
                                   ": type mismatch: input 'image' of node 's' (image.smooth) takes image but 'x' is scalars\n"
                                   "help: connect an output of type image");
}

TEST_CASE("a param without a value is one error", "[graph_load]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  a:\n    type: test.count\n    params:\n      value:\n");
  CHECK(only_error(g).str() == "error: " + where(g, 6, 7) + ": param 'value' has no value\n"
                               "help: give it a value, or remove it to use the default");
}

TEST_CASE("mistakes inside a subgraph are reported in the subgraph's file, once", "[graph_load]") {
  TempDir dir;
  auto sub = write_yaml(dir, "sub.yaml",
                        "morphflow: 1\n"
                        "inputs:\n  x: {type: scalars}\n"
                        "nodes:\n  inner: {type: test.cont, in: {a: x}}\n"
                        "outputs:\n  y: {from: inner.out}\n");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  one: {graph: sub.yaml, in: {x: src.out}}\n"
                      "  two: {graph: sub.yaml, in: {x: src.out}}\n");
  CHECK(only_error(g).str() == "error: " + where(sub, 5, 17) + ": unknown node type 'test.cont'\nhelp: did you mean 'test.count'?");
  write_yaml(dir, "sub.yaml", "morphflow: 1\nnodes: [\n");
  auto d = only_error(g);
  CHECK(d.loc.file == sub.string());
  CHECK(d.message.rfind("YAML syntax error: ", 0) == 0);
  // A missing subgraph file is reported where each node names it.
  fs::remove(sub);
  auto missing = lines_of(load_errors(g));
  INFO(joined(missing));
  REQUIRE(missing.size() == 2);
  for (int i = 0; i < 2; ++i)
    CHECK(missing[i] == "error: " + where(g, 4 + i, 16) + ": subgraph file 'sub.yaml' does not exist: " + sub.string() +
                            "\nhelp: the path is relative to the graph file that uses it");
}

TEST_CASE("--set and --sweep reach a param inside a subgraph node", "[graph_load]") {
  TempDir dir;
  write_yaml(dir, "sub.yaml",
             "morphflow: 1\n"
             "inputs:\n  x: {type: scalars}\n"
             "nodes:\n  inner: {type: test.count, in: {a: x}}\n"
             "outputs:\n  y: {from: inner.out}\n");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  sub: {graph: sub.yaml, in: {x: src.out}, params: {inner.value: 5}}\n");
  Overrides set;
  set.set = {{"sub.inner.value", "7"}};
  auto pipe = load_pipeline(test_registry(), g, set);
  CHECK(std::get<double>(pipe.nodes[pipe.find("sub/inner", "base")].params[0].literal) == 7);
  Overrides sweep;
  sweep.sweeps = {{"sub.inner.value", "1,2"}};
  auto swept = load_pipeline(test_registry(), g, sweep);
  CHECK(swept.variants == std::vector<std::string>{"sub.inner.value=1", "sub.inner.value=2"});
  CHECK(std::get<double>(swept.nodes[swept.find("sub/inner", "sub.inner.value=2")].params[0].literal) == 2);
  CHECK(swept.find("src", "sub.inner.value=1") == swept.find("src", "sub.inner.value=2"));
  Overrides wrong;
  wrong.set = {{"sub.inner.nope", "1"}};
  CHECK(only_error(g, wrong).str() == "error: --set sub.inner.nope: node 'sub/inner' (test.count) has no param 'nope'\n"
                                      "help: run `morphflow nodes test.count` to list its params");
}

TEST_CASE("a variant can change a param inside a subgraph node", "[graph_load]") {
  TempDir dir;
  write_yaml(dir, "sub.yaml",
             "morphflow: 1\n"
             "inputs:\n  x: {type: scalars}\n"
             "nodes:\n"
             "  first: {type: test.count, in: {a: x}}\n"
             "  second: {type: test.count, in: {a: first.out}}\n"
             "outputs:\n  y: {from: second.out}\n");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  src: {type: test.count}\n"
                      "  sub: {graph: sub.yaml, in: {x: src.out}}\n"
                      "variants:\n  later: {sub: {params: {second.value: 3}}}\n");
  auto pipe = load_pipeline(test_registry(), g);
  std::map<std::string, int> instances;
  for (const auto& n : pipe.nodes) ++instances[n.id];
  CHECK(instances == std::map<std::string, int>{{"src", 1}, {"sub/first", 1}, {"sub/second", 2}});
}

TEST_CASE("every shipped graph loads without errors", "[graph_load]") {
  int found = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(MF_SOURCE_DIR) / "graphs")) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    INFO(e.path().string());
    ++found;
    try {
      load_pipeline(test_registry(), e.path());
    } catch (const GraphError& err) {
      // The demo's inputs are generated by `morphflow demo`, real-data graphs read ../shared/data: a missing
      // input file is not the graph's fault, anything else is.
      const bool only_missing_inputs = std::all_of(err.diagnostics().begin(), err.diagnostics().end(), [](const Diagnostic& d) {
        return d.message.rfind("input file of '", 0) == 0 && d.message.find("' does not exist: ") != std::string::npos;
      });
      if (only_missing_inputs) WARN("not checked, input files absent: " << e.path().filename().string());
      else FAIL(err.what());
    }
  }
  CHECK(found > 0);  // the demo graph itself is run by the CLI tests
}

}  // namespace mf::test
