// framework/graph_parse.cpp: YAML structure errors, unknown keys and duplicate keys, with file:line:column.
#include "test_support.h"

namespace mf::test {

TEST_CASE("a YAML syntax error is reported at its line and column", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, params: {value: 1}\n"
                      "  b: {type: test.count}\n");
  auto d = only_error(g);
  CHECK(d.loc.file == g.string());
  CHECK(d.loc.line == 4);
  CHECK(d.loc.column == 3);
  CHECK(d.message.rfind("YAML syntax error: ", 0) == 0);
  CHECK(d.help == "check the indentation and brackets near this line");
  CHECK(d.str().rfind("error: " + g.string() + ":4:3: YAML syntax error: ", 0) == 0);
}

TEST_CASE("an unknown top-level key is reported with the nearest allowed key", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "noodes:\n"
                      "  a: {type: test.count}\n");
  auto d = only_error(g);
  CHECK(d.str() == "error: " + g.string() + ":2:1: unknown key 'noodes' in the graph\n"
                   "help: did you mean 'nodes'? allowed keys: morphflow, doc, inputs, nodes, outputs, variants, better");
}

TEST_CASE("an unknown key in a node is reported with the nearest allowed key", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, parmas: {value: 2}}\n");
  auto d = only_error(g);
  CHECK(d.loc.line == 3);
  CHECK(d.loc.column == 25);
  CHECK(d.message == "unknown key 'parmas' in node 'a'");
  CHECK(d.help == "did you mean 'params'? allowed keys: type, graph, in, params, doc");
}

TEST_CASE("duplicate node ids are reported at the second one, with the first's position", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count}\n"
                      "  b: {type: test.count}\n"
                      "  a: {type: test.count, params: {value: 2}}\n");
  auto d = only_error(g);
  CHECK(d.str() == "error: " + g.string() + ":5:3: duplicate node id 'a' (first at " + g.string() + ":3:3)\n"
                   "help: give every node its own id");
}

TEST_CASE("a param given twice is an error at both places, not the last one silently", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, params: {value: 2, value: 3}}\n");
  CHECK(only_error(g).str() == "error: " + g.string() + ":3:44: duplicate param 'value' in node 'a' (first at " + g.string() +
                                   ":3:34)\nhelp: set each param once");
}

TEST_CASE("a second top-level section is an error, not ignored", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count}\n"
                      "nodes:\n"
                      "  b: {type: test.count}\n");
  CHECK(only_error(g).str() == "error: " + g.string() + ":4:1: duplicate key 'nodes' in the graph (first at " + g.string() +
                                   ":2:1)\nhelp: write each key once");
}

TEST_CASE("duplicate output names and repeated keys inside an entry are errors", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  x: {type: scalars, type: image}\n"
                      "  x: {type: scalars}\n"
                      "nodes:\n"
                      "  a: {type: test.count, in: {a: x, a: x}}\n"
                      "outputs:\n"
                      "  r: {from: a.out, path: r.mfv}\n"
                      "  r: {from: a.out, path: s.mfv}\n"
                      "variants:\n"
                      "  v: {a: {params: {value: 2}}, a: {params: {salt: 1}}}\n"
                      "  v: {a: {params: {value: 3}}}\n");
  std::vector<std::string> got;
  for (const auto& d : load_errors(g))  // the inputs have no files either: not what this test is about
    if (d.message.rfind("duplicate ", 0) == 0) got.push_back(d.loc.str() + ": " + d.message + " | " + d.help);
  const auto at = [&](int line, int column) { return g.string() + ":" + std::to_string(line) + ":" + std::to_string(column); };
  const std::vector<std::string> expected{
      at(4, 3) + ": duplicate input name 'x' (first at " + at(3, 3) + ") | give every input its own name",
      at(3, 22) + ": duplicate key 'type' in input 'x' (first at " + at(3, 7) + ") | write each key once",
      at(6, 36) + ": duplicate input port 'a' in node 'a' (first at " + at(6, 30) + ") | connect each input port once",
      at(9, 3) + ": duplicate output name 'r' (first at " + at(8, 3) + ") | give every output its own name",
      at(12, 3) + ": duplicate variant name 'v' (first at " + at(11, 3) + ") | give every variant its own name",
      at(11, 32) + ": duplicate node 'a' in variant 'v' (first at " + at(11, 7) +
          ") | change each node once per variant, in one mapping",
  };
  CHECK(got == expected);
}

TEST_CASE("an empty graph file is reported at its first line", "[graph_parse]") {
  TempDir dir;
  const std::string help =
      "help: start it with the line 'morphflow: 1', then 'inputs:', 'nodes:' and 'outputs:' (see graphs/demo.yaml)";
  auto empty = write_yaml(dir, "empty.yaml", "");
  CHECK(only_error(empty).str() == "error: " + empty.string() + ":1:1: graph file is empty\n" + help);
  auto comments = write_yaml(dir, "comments.yaml", "# nothing yet\n\n");
  CHECK(only_error(comments).str() == "error: " + comments.string() + ":1:1: graph file is empty\n" + help);
  // An empty subgraph is that one error, not also one for each port its parent uses.
  auto parent = write_yaml(dir, "parent.yaml",
                           "morphflow: 1\n"
                           "nodes:\n"
                           "  s: {graph: empty.yaml, in: {x: t.out}}\n"
                           "  t: {type: test.count}\n"
                           "  u: {type: test.count, in: {a: s.y}}\n");
  CHECK(only_error(parent).str() == "error: " + empty.string() + ":1:1: graph file is empty\n" + help);
}

TEST_CASE("a missing format line and an unsupported version are errors", "[graph_parse]") {
  TempDir dir;
  auto missing = write_yaml(dir, "missing.yaml", "nodes:\n  a: {type: test.count}\n");
  CHECK(only_error(missing).str() == "error: " + missing.string() + ":1:1: missing 'morphflow: 1' at the top of the graph\n"
                                     "help: add the line 'morphflow: 1'");
  auto v2 = write_yaml(dir, "v2.yaml", "morphflow: 2\nnodes:\n  a: {type: test.count}\n");
  CHECK(only_error(v2).str() == "error: " + v2.string() + ":1:12: unsupported graph format version '2'\n"
                                "help: this morphflow reads 'morphflow: 1'");
}

TEST_CASE("a graph that is not a mapping is refused", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "- morphflow: 1\n");
  CHECK(only_error(g).str() == "error: " + g.string() +
                                   ":1:1: a graph file must be a mapping with 'morphflow: 1', 'inputs', 'nodes' and 'outputs'\n"
                                   "help: start it with the line 'morphflow: 1', then 'inputs:', 'nodes:' and 'outputs:' "
                                   "(see graphs/demo.yaml)");
}

TEST_CASE("a node without a type or graph says what to add", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {params: {value: 2}}\n");
  auto d = only_error(g);
  CHECK(d.loc.line == 3);
  CHECK(d.loc.column == 6);
  CHECK(d.message == "node 'a' has neither 'type' nor 'graph'");
  CHECK(d.help == "add 'type: domain.verb' (see `morphflow nodes`) or 'graph: file.yaml'");
}

TEST_CASE("a node id with a dot is refused", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a.b: {type: test.count}\n");
  CHECK(only_error(g).str() == "error: " + g.string() + ":3:3: node id 'a.b' contains '.', '/' or a space\n"
                               "help: use letters, digits and '_'");
}

TEST_CASE("a list used as a mapping key is an error at its position, not a crash", "[graph_parse]") {
  TempDir dir;
  // Found by fuzz_graph: yaml-cpp's conversion of such a key threw out of the parser.
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count, ? [x, y] : 1}\n");
  auto d = only_error(g);
  CHECK(d.loc.line == 3);
  CHECK(d.message == "a key must be a plain name, not a list or mapping");
  CHECK(d.help == "write the key as a single word, e.g. sigma_mm: 2");
}

TEST_CASE("a missing graph file is one clear error", "[graph_parse]") {
  TempDir dir;
  const auto g = dir / "nowhere.yaml";
  CHECK(only_error(g).str() == "error: " + g.string() + ": graph file '" + g.string() + "' does not exist\nhelp: check the path");
}

TEST_CASE("an input without a type and an output without a source are both reported", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n"
                      "  x: {default: x.mfv}\n"
                      "nodes:\n"
                      "  a: {type: test.count}\n"
                      "outputs:\n"
                      "  y: {path: y.mfv}\n");
  auto diags = load_errors(g);
  std::vector<std::string> messages;
  for (const auto& d : diags) messages.push_back(d.loc.str() + ": " + d.message);
  CHECK(messages == std::vector<std::string>{g.string() + ":3:6: input 'x' has no type",
                                             g.string() + ":7:6: output 'y' has no 'from'"});
}

}  // namespace mf::test
