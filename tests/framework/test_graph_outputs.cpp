// framework/graph_load.cpp, output paths: never over an input file of the run or over another output,
// and listed resolved (absolute) for `plan`.
#include "test_support.h"

namespace mf::test {

namespace {

const char* kOverwriteHelp = "help: give output 'sum' another path (in the graph, or --output sum=PATH): a run never replaces its own inputs";

// Input x = d/x.mfv; output sum at `path`.
fs::path graph_with_output(const TempDir& dir, const std::string& path) {
  write_value(*scalars_of(1), dir / "d/x.mfv");
  return write_yaml(dir, "g.yaml",
                    "morphflow: 1\n"
                    "inputs:\n  x: {type: scalars, default: d/x.mfv}\n"
                    "nodes:\n  a: {type: test.count, in: {a: x}}\n"
                    "outputs:\n  sum: {from: a.out, path: " + path + "}\n");
}

}  // namespace

TEST_CASE("an output whose default path is an input's default file is refused at load time", "[graph_outputs]") {
  TempDir dir;
  auto g = graph_with_output(dir, "d/x.mfv");
  CHECK(only_error(g).str() == "error: " + where(g, 7, 28) + ": output 'sum' would overwrite the file of input 'x' (" +
                                   where(g, 3, 31) + "): " + (dir / "d/x.mfv").string() + "\n" + kOverwriteHelp);
}

TEST_CASE("--output naming an input's file is refused however the path is spelt", "[graph_outputs]") {
  TempDir dir;
  auto g = graph_with_output(dir, "out/sum.mfv");
  const auto input = (dir / "d/x.mfv").string();
  Overrides o;
  o.inputs = {{"x", input}};
  o.outputs = {{"sum", (dir / "d/../d/./x.mfv").string()}};
  CHECK(only_error(g, o).str() == "error: --output sum: output 'sum' would overwrite the file of input 'x' (--input x): " +
                                      input + "\n" + kOverwriteHelp);
  // Another name for the same file (a hard link) is the same inode.
  fs::create_hard_link(input, dir / "link.mfv");
  o.outputs = {{"sum", (dir / "link.mfv").string()}};
  CHECK(only_error(g, o).str() == "error: --output sum: output 'sum' would overwrite the file of input 'x' (--input x): " +
                                      (dir / "link.mfv").string() + " is " + input + "\n" + kOverwriteHelp);
}

TEST_CASE("two outputs on one path are refused with both locations", "[graph_outputs]") {
  TempDir dir;
  write_value(*scalars_of(1), dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  a: {type: test.count}\n  b: {type: test.count}\n"
                      "outputs:\n"
                      "  first: {from: a.out, path: out/r.mfv}\n"
                      "  second: {from: b.out, path: ./out/../out/r.mfv}\n");
  CHECK(only_error(g).str() == "error: " + where(g, 7, 31) + ": output 'second' would write the same file as output 'first' (" +
                                   where(g, 6, 30) + "): " + (dir / "out/r.mfv").string() + "\nhelp: give every output its own path");
  Overrides o;
  o.outputs = {{"first", (dir / "one.mfv").string()}, {"second", (dir / "one.mfv").string()}};
  CHECK(only_error(g, o).str() == "error: --output second: output 'second' would write the same file as output 'first' "
                                  "(--output first): " + (dir / "one.mfv").string() + "\nhelp: give every output its own path");
}

TEST_CASE("plan_outputs lists every written output at its absolute path, also outside the graph's folder", "[graph_outputs]") {
  TempDir dir;
  auto g = write_yaml(dir, "a/b/c/g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  a: {type: test.count}\n"
                      "outputs:\n"
                      "  up: {from: a.out, path: ../../../up.mfv}\n"
                      "  kept: {from: a.out}\n"
                      "  here: {from: a.out, path: ./out/here.mfv}\n");
  auto pipe = load_pipeline(test_registry(), g);
  CHECK(plan_outputs(pipe) == std::vector<std::string>{"write  up -> " + (dir / "up.mfv").string(),
                                                       "write  here -> " + (dir / "a/b/c/out/here.mfv").string()});
  Overrides sweep;
  sweep.sweeps = {{"a.value", "1,2"}};
  auto swept = load_pipeline(test_registry(), g, sweep);
  CHECK(plan_outputs(swept) == std::vector<std::string>{
                                   "write  up (a.value=1) -> " + (dir / "a.value=1/up.mfv").string(),
                                   "write  here (a.value=1) -> " + (dir / "a/b/c/out/a.value=1/here.mfv").string(),
                                   "write  up (a.value=2) -> " + (dir / "a.value=2/up.mfv").string(),
                                   "write  here (a.value=2) -> " + (dir / "a/b/c/out/a.value=2/here.mfv").string()});
}

TEST_CASE("morphflow plan prints where each output would be written", "[graph_outputs][cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "a/graphs/g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n"
                      "outputs:\n  img: {from: p.image, path: ../../elsewhere/p.mfv}\n");
  auto r = run_morphflow(dir, {"plan", g.string(), "--cache", (dir / "cache").string()});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out == "run    p (image.phantom): never ran for this graph in this cache\n"
                 "write  img -> " + (dir / "elsewhere/p.mfv").string() + "\n");
}

TEST_CASE("morphflow run refuses to overwrite its input, exits 2 and leaves the file alone", "[graph_outputs][cli]") {
  TempDir dir;
  write_value(*make_image(4, 4, 4, [](auto i, auto, auto) { return i; }), dir / "x.mfv");
  const std::string before = read_file(dir / "x.mfv");
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "inputs:\n  noisy: {type: image}\n"
                      "nodes:\n  s: {type: image.smooth, in: {image: noisy}}\n"
                      "outputs:\n  denoised: {from: s.smoothed, path: out.mfv}\n");
  auto r = run_morphflow(dir, {"run", g.string(), "--cache", (dir / "cache").string(), "--input",
                               "noisy=" + (dir / "x.mfv").string(), "--output", "denoised=" + (dir / "x.mfv").string()});
  CHECK(r.exit_code == 2);
  CHECK(r.err == "error: --output denoised: output 'denoised' would overwrite the file of input 'noisy' (--input noisy): " +
                     (dir / "x.mfv").string() +
                     "\nhelp: give output 'denoised' another path (in the graph, or --output denoised=PATH): a run never "
                     "replaces its own inputs\n");
  CHECK(read_file(dir / "x.mfv") == before);
}

}  // namespace mf::test
