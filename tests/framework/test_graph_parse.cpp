// framework/graph_parse.cpp: YAML structure errors, unknown keys and duplicate ids, with file:line:column.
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
                   "help: did you mean 'nodes'? allowed keys: morphflow, doc, inputs, nodes, outputs, variants");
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

TEST_CASE("duplicate node ids are reported at the second one", "[graph_parse]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  a: {type: test.count}\n"
                      "  b: {type: test.count}\n"
                      "  a: {type: test.count, params: {value: 2}}\n");
  auto d = only_error(g);
  CHECK(d.str() == "error: " + g.string() + ":5:3: duplicate node id 'a'\nhelp: give every node its own id");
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
  CHECK(only_error(g).message == "a graph file must be a mapping with 'morphflow: 1', 'inputs', 'nodes' and 'outputs'");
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
