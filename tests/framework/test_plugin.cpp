// framework/plugin.cpp: loading the example plugin, refusing a wrong ABI, a missing file or a non-plugin.
#include "framework/plugin.h"

#include "nodes/image/phantom.h"
#include "test_support.h"

namespace mf::test {

namespace {

void expect_error(Registry& r, const fs::path& path, const std::string& what, const std::string& help) {
  try {
    load_plugin(r, path);
    FAIL("loaded " << path.string());
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == what);
    CHECK(e.help() == help);
  }
}

struct EnvVar {
  EnvVar(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~EnvVar() { ::unsetenv(name_); }
  const char* name_;
};

}  // namespace

TEST_CASE("the example plugin registers example.threshold", "[plugin]") {
  Registry r;
  register_builtin(r);
  CHECK(r.find("example.threshold") == nullptr);
  load_plugin(r, MF_EXAMPLE_PLUGIN);
  const NodeType* t = r.find("example.threshold");
  REQUIRE(t);
  CHECK(t->version == 1);
  REQUIRE(t->inputs.size() == 1);
  CHECK(t->inputs[0].type == "image");
  REQUIRE(t->params.size() == 2);
  CHECK(t->params[0].name == "level");
}

TEST_CASE("a plugin node runs in a graph", "[plugin]") {
  Registry r;
  register_builtin(r);
  load_plugin(r, MF_EXAMPLE_PLUGIN);
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [20, 18, 16], seed: 2}}\n"
                      "  mask: {type: example.threshold, in: {image: p.image}, params: {level: 50}}\n"
                      "  st: {type: image.stats, in: {image: mask.mask}}\n"
                      "outputs:\n  mask: {from: mask.mask, path: mask.mfv}\n");
  auto pipe = load_pipeline(r, g);
  Cache cache(dir / "cache");
  auto report = run_pipeline(r, pipe, cache, {});
  INFO(statuses(report));
  REQUIRE(report.ok());

  nodes::image::PhantomParams p;
  p.dims = {20, 18, 16};
  p.seed = 2;
  const auto phantom = nodes::image::phantom_run({}, p, null_context()).image;
  const auto above = std::count_if(phantom->data.begin(), phantom->data.end(), [](float v) { return v > 50.0f; });
  REQUIRE(above > 0);
  REQUIRE(above < static_cast<long>(phantom->data.size()));
  double mean = 0;
  for (const auto& n : record_of(report, "st").numbers)
    if (n.name == "stats.mean") mean = n.value;
  CHECK(mean == Approx(static_cast<double>(above) / phantom->data.size()).epsilon(1e-12));
  CHECK(fs::exists(dir / "mask.mfv"));
  // And the second run is cached, plugin node included.
  auto again = run_pipeline(r, pipe, cache, {});
  CHECK(count_status(again, NodeStatus::Cached) == 3);
}

TEST_CASE("a plugin built for another ABI is refused naming both versions", "[plugin]") {
  Registry r;
  register_builtin(r);
  const std::string path = MF_WRONG_ABI_PLUGIN;
  expect_error(r, path,
               "plugin " + path + " was built for plugin ABI " + std::to_string(kPluginAbi + 100) +
                   ", this morphflow has ABI " + std::to_string(kPluginAbi),
               "rebuild the plugin against this version of morphflow");
  Registry builtin;
  register_builtin(builtin);
  CHECK(r.nodes().size() == builtin.nodes().size());  // nothing was added
}

TEST_CASE("a missing plugin file is a clear error", "[plugin]") {
  Registry r;
  TempDir dir;
  const auto path = dir / "no_such_plugin.so";
  expect_error(r, path, "plugin " + path.string() + " does not exist", "check the --plugin path");
}

TEST_CASE("a file that is not a shared library is refused", "[plugin]") {
  Registry r;
  TempDir dir;
  const auto path = write_file(dir / "fake.so", "not an ELF file");
  try {
    load_plugin(r, path);
    FAIL("loaded a text file");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).rfind("cannot load plugin " + path.string() + ": ", 0) == 0);
    CHECK(e.help() == "build the plugin against this morphflow (same compiler and framework headers)");
  }
}

TEST_CASE("a shared library without the plugin entry points is refused", "[plugin]") {
  Registry r;
  const fs::path lib = fs::path(MF_BINARY_DIR) / "framework" / "libmf_framework.so";
  REQUIRE(fs::exists(lib));
  expect_error(r, lib, lib.string() + " is not a morphflow plugin (it lacks morphflow_plugin_abi or morphflow_register_plugin)",
               "export both with MORPHFLOW_PLUGIN_EXPORT (see plugins/example)");
}

TEST_CASE("MORPHFLOW_PLUGIN_PATH loads plugin files and folders", "[plugin]") {
  {
    Registry r;
    register_builtin(r);
    EnvVar env("MORPHFLOW_PLUGIN_PATH", std::string("::") + MF_EXAMPLE_PLUGIN);
    load_plugins_from_env(r);
    CHECK(r.find("example.threshold"));
  }
  {
    TempDir dir;
    fs::create_directories(dir / "plugins");
    fs::copy_file(MF_EXAMPLE_PLUGIN, dir / "plugins/example.so");
    write_file(dir / "plugins/readme.txt", "not a plugin, and ignored");
    Registry r;
    register_builtin(r);
    EnvVar env("MORPHFLOW_PLUGIN_PATH", (dir / "plugins").string());
    load_plugins_from_env(r);
    CHECK(r.find("example.threshold"));
  }
  {
    Registry r;
    register_builtin(r);
    ::unsetenv("MORPHFLOW_PLUGIN_PATH");
    load_plugins_from_env(r);
    CHECK(r.find("example.threshold") == nullptr);
  }
}

}  // namespace mf::test
