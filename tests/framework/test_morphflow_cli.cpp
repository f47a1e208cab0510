// tools/morphflow.cpp, driven as a child process: exit codes, reports, two processes on one cache,
// plan/dot/nodes/cache subcommands, sweeps and plugins.
#include <cstring>
#include <nlohmann/json.hpp>

#include "framework/plugin.h"
#include "test_support.h"

namespace mf::test {

using nlohmann::json;

namespace {

const char* kImageGraph =
    "morphflow: 1\n"
    "nodes:\n"
    "  p: {type: image.phantom, params: {dims: [40, 36, 32], seed: 5}}\n"
    "  q: {type: image.phantom, params: {dims: [40, 36, 32], seed: 5, deform_mm: 3}}\n"
    "  sp: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: 2}}\n"
    "  sq: {type: image.smooth, in: {image: q.image}, params: {sigma_mm: 2}}\n"
    "  d: {type: image.arith, in: {a: sp.smoothed, b: sq.smoothed}, params: {op: abs_diff}}\n"
    "  st: {type: image.stats, in: {image: d.result}}\n"
    "outputs:\n"
    "  difference: {from: d.result, path: out/difference.mfv}\n";

std::map<std::string, std::string> report_statuses(const fs::path& report) {
  std::map<std::string, std::string> out;
  const json j = json::parse(read_file(report));
  for (const auto& n : j.at("nodes")) out[n.at("id").get<std::string>()] = n.at("status").get<std::string>();
  return out;
}

std::string cache_arg(const TempDir& dir) { return (dir / "cache").string(); }

}  // namespace

TEST_CASE("run on a graph with validation errors exits 2, prints them all and runs nothing", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [8, 8, 8]}}\n"
                      "  s: {type: image.smoth, in: {image: p.image}}\n"
                      "  t: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: -3}}\n"
                      "outputs:\n  img: {from: p.image, path: out/p.mfv}\n");
  auto r = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--report", (dir / "report.json").string()});
  CHECK(r.exit_code == 2);
  CHECK(r.err == "error: " + g.string() + ":4:13: unknown node type 'image.smoth'\n"
                 "help: did you mean 'image.smooth'?\n"
                 "error: " + g.string() + ":5:68: param 'sigma_mm' of node 't' (image.smooth) = -3 is below 0\n"
                 "help: in mm: Gaussian standard deviation; 0 copies the input\n");
  CHECK(r.out.empty());
  CHECK(cache_entry_count(dir / "cache") == 0);
  CHECK_FALSE(fs::exists(dir / "out"));
  CHECK_FALSE(fs::exists(dir / "report.json"));
}

TEST_CASE("run writes outputs and a report, and a rerun is all cached", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  const auto report = (dir / "report.json").string();
  auto first = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--report", report, "--threads", "2"});
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  CHECK(fs::exists(dir / "out/difference.mfv"));
  for (const auto& [id, status] : report_statuses(report)) CHECK(status == "ran");
  CHECK(first.out.find("\nst    image.stats    ran      ") != std::string::npos);

  auto second = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--report", report, "--quiet"});
  INFO(second.err);
  REQUIRE(second.exit_code == 0);
  CHECK(second.out.empty());
  const auto statuses = report_statuses(report);
  CHECK(statuses.size() == 6);
  for (const auto& [id, status] : statuses) CHECK(status == "cached");
}

TEST_CASE("the no-change rerun of a 20-node graph through the command line runs nothing", "[cli]") {
  TempDir dir;
  std::string yaml = "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [24, 24, 24]}}\n";
  for (int i = 1; i <= 9; ++i)
    yaml += "  s" + std::to_string(i) + ": {type: image.smooth, in: {image: p.image}, params: {sigma_mm: " + std::to_string(i) + "}}\n";
  for (int i = 1; i <= 5; ++i)
    yaml += "  d" + std::to_string(i) + ": {type: image.arith, in: {a: s" + std::to_string(i) + ".smoothed, b: s" +
            std::to_string(i + 1) + ".smoothed}, params: {op: subtract}}\n";
  for (int i = 1; i <= 5; ++i) yaml += "  st" + std::to_string(i) + ": {type: image.stats, in: {image: d" + std::to_string(i) + ".result}}\n";
  auto g = write_yaml(dir, "g.yaml", yaml);
  const auto report = (dir / "report.json").string();
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  const auto t0 = Clock::now();
  auto again = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", report});
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  WARN("no-change rerun of the 20-node graph (morphflow run, whole process): " << seconds * 1000 << " ms");
  REQUIRE(again.exit_code == 0);
  const auto statuses = report_statuses(report);
  CHECK(statuses.size() == 20);
  for (const auto& [id, status] : statuses) CHECK(status == "cached");
}

TEST_CASE("a failing node makes run exit 1 with the error and its help", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [8, 8, 8]}}\n"
                      "  zero: {type: image.arith, in: {a: p.image}, params: {op: multiply, constant: 0}}\n"
                      "  st: {type: image.stats, in: {image: p.image, mask: zero.result}}\n");
  auto r = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"});
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("error: node 'st' (image.stats) failed: the mask selects no voxel\n"
                   "help: a mask voxel counts when its value is above 0.5\n") != std::string::npos);
}

TEST_CASE("two processes running one graph on one cache both succeed with identical outputs", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  std::vector<pid_t> pids;
  for (const char* name : {"one", "two"})
    pids.push_back(spawn({MF_MORPHFLOW_EXE, "run", g.string(), "--cache", cache_arg(dir), "--quiet", "--threads", "1",
                          "--output", "difference=" + (dir / name / "difference.mfv").string(), "--report",
                          (dir / name / "report.json").string()},
                         dir / (std::string(name) + ".stdout"), dir / (std::string(name) + ".stderr")));
  std::vector<int> codes;
  for (pid_t pid : pids) codes.push_back(wait_exit(pid));
  INFO(read_file(dir / "one.stderr") << read_file(dir / "two.stderr"));
  CHECK(codes == std::vector<int>{0, 0});
  const auto one = read_file(dir / "one/difference.mfv");
  CHECK_FALSE(one.empty());
  CHECK(one == read_file(dir / "two/difference.mfv"));
  CHECK(report_statuses(dir / "one/report.json").size() == 6);
  Cache cache(dir / "cache");
  CHECK(cache.verify(test_registry()).empty());
  CHECK(cache_entry_count(dir / "cache") == 6);
  CHECK(temp_files_under(dir.path()).empty());
  // Whatever each process computed or found, a third run finds everything.
  auto third = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", (dir / "r3.json").string()});
  REQUIRE(third.exit_code == 0);
  for (const auto& [id, status] : report_statuses(dir / "r3.json")) CHECK(status == "cached");
}

TEST_CASE("global options are accepted before or after the subcommand", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n");
  CHECK(run_morphflow(dir, {"--cache", cache_arg(dir), "run", g.string(), "--quiet"}).exit_code == 0);
  auto after = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", (dir / "r.json").string()});
  INFO(after.err);
  CHECK(after.exit_code == 0);
  CHECK(report_statuses(dir / "r.json") == std::map<std::string, std::string>{{"p", "cached"}});
}

TEST_CASE("the MORPHFLOW_CACHE variable chooses the cache", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [4, 4, 4]}}\n");
  auto r = run_morphflow(dir, {"run", g.string(), "--quiet"}, {"MORPHFLOW_CACHE=" + (dir / "envcache").string()});
  REQUIRE(r.exit_code == 0);
  CHECK(cache_entry_count(dir / "envcache") == 1);
}

TEST_CASE("plan reports the changed param and runs nothing", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  const int entries = cache_entry_count(dir / "cache");
  auto plan = run_morphflow(dir, {"plan", g.string(), "--cache", cache_arg(dir), "--set", "sq.sigma_mm=3", "--set",
                                  "sp.sigma_mm=2.0"});
  INFO(plan.err);
  REQUIRE(plan.exit_code == 0);
  CHECK(plan.out == "cached p (image.phantom)\n"
                    "cached q (image.phantom)\n"
                    "cached sp (image.smooth)\n"
                    "run    sq (image.smooth): param 'sigma_mm' changed: 2 -> 3\n"
                    "maybe  d (image.arith): waits for sq (skipped if its new output equals the cached one)\n"
                    "maybe  st (image.stats): waits for d (skipped if its new output equals the cached one)\n"
                    "write  difference -> " + (dir / "out/difference.mfv").string() + "\n");
  CHECK(cache_entry_count(dir / "cache") == entries);
}

TEST_CASE("several --set options all apply", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  auto plan = run_morphflow(dir, {"plan", g.string(), "--cache", cache_arg(dir), "--set", "sq.sigma_mm=3", "--set",
                                  "sp.sigma_mm=4"});
  REQUIRE(plan.exit_code == 0);
  CHECK(plan.out.find("run    sp (image.smooth): param 'sigma_mm' changed: 2 -> 4\n") != std::string::npos);
  CHECK(plan.out.find("run    sq (image.smooth): param 'sigma_mm' changed: 2 -> 3\n") != std::string::npos);
}

TEST_CASE("dot colours the nodes by the statuses of a report", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  const auto report = (dir / "report.json").string();
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", report}).exit_code == 0);
  auto dot = run_morphflow(dir, {"dot", g.string(), "--report", report});
  REQUIRE(dot.exit_code == 0);
  CHECK(dot.out.find("[label=\"st\\nimage.stats\", fillcolor=palegreen];") != std::string::npos);
  CHECK(dot.out.find("fillcolor=white];") == std::string::npos);
  auto plain = run_morphflow(dir, {"dot", g.string()});
  CHECK(plain.out.find("[label=\"st\\nimage.stats\", fillcolor=white];") != std::string::npos);
}

TEST_CASE("a sweep on the command line writes a comparison table with one row per variant", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [10, 10, 10]}}\n"
                      "  s: {type: image.smooth, in: {image: p.image}}\n"
                      "  st: {type: image.stats, in: {image: s.smoothed}}\n");
  const auto report = (dir / "report.json").string();
  auto r = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", report, "--sweep",
                               "s.sigma_mm=0,1,2"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto csv = read_file(dir / "report.comparison.csv");
  std::istringstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() == 4);
  CHECK(lines[0] == "variant,st.stats.mean,st.stats.sd,st.stats.min,st.stats.max,st.stats.voxels");
  CHECK(lines[1].rfind("s.sigma_mm=0,", 0) == 0);
  CHECK(lines[2].rfind("s.sigma_mm=1,", 0) == 0);
  CHECK(lines[3].rfind("s.sigma_mm=2,", 0) == 0);
  // The voxel count is the same in every variant: said once above a table of what differs.
  const auto md = read_file(dir / "report.comparison.md");
  CHECK(md.rfind("Same in all 3 variants: st.stats.voxels = 1000\n\n| variant | st.stats.mean | st.stats.sd |", 0) == 0);
  CHECK(std::count(md.begin(), md.end(), '\n') == 7);
  // p is shared by all three variants: it appears once in the report.
  int phantoms = 0;
  const json j = json::parse(read_file(report));
  for (const auto& n : j.at("nodes")) phantoms += n.at("id") == "p";
  CHECK(phantoms == 1);
}

TEST_CASE("nodes lists, describes and exports the registry", "[cli]") {
  TempDir dir;
  auto list = run_morphflow(dir, {"nodes"});
  REQUIRE(list.exit_code == 0);
  CHECK(list.out.find("image.smooth  ") != std::string::npos);
  auto one = run_morphflow(dir, {"nodes", "image.smooth"});
  REQUIRE(one.exit_code == 0);
  CHECK(one.out.rfind("image.smooth (version 1)\n", 0) == 0);
  auto typo = run_morphflow(dir, {"nodes", "image.smoth"});
  CHECK(typo.exit_code == 1);
  CHECK(typo.err == "error: unknown node type 'image.smoth'\nhelp: did you mean 'image.smooth'?\n");
  auto js = run_morphflow(dir, {"nodes", "--json"});
  REQUIRE(js.exit_code == 0);
  CHECK(json::parse(js.out).at("nodes").contains("image.phantom"));
}

TEST_CASE("cache subcommands list, measure, verify, collect and clear", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml", kImageGraph);
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  auto ls = run_morphflow(dir, {"cache", "ls", "--cache", cache_arg(dir)});
  REQUIRE(ls.exit_code == 0);
  CHECK(std::count(ls.out.begin(), ls.out.end(), '\n') == 6);
  CHECK(ls.out.find("image.phantom v1  image:image  displacement:field") != std::string::npos);
  auto du = run_morphflow(dir, {"cache", "du", "--cache", cache_arg(dir)});
  CHECK(du.out.rfind("6 entries, ", 0) == 0);
  auto verify = run_morphflow(dir, {"cache", "verify", "--cache", cache_arg(dir)});
  CHECK(verify.exit_code == 0);
  CHECK(verify.out == "all entries intact\n");

  // Damage one entry: verify reports it, removes it and exits 1.
  auto entries = Cache(dir / "cache").list();
  REQUIRE(entries.size() == 6);
  const auto victim = Cache(dir / "cache").entry_path(entries[0].key);
  {
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(victim) - 1));
    f.put('\x7f');
  }
  auto damaged = run_morphflow(dir, {"cache", "verify", "--cache", cache_arg(dir)});
  CHECK(damaged.exit_code == 1);
  CHECK(damaged.out.find("removed ") == 0);
  CHECK(damaged.out.find("1 damaged entries removed\n") != std::string::npos);
  CHECK_FALSE(fs::exists(victim));

  auto gc = run_morphflow(dir, {"cache", "gc", "--max-size", "0", "--cache", cache_arg(dir)});
  CHECK(gc.exit_code == 0);
  CHECK(gc.out.rfind("freed ", 0) == 0);
  CHECK(cache_entry_count(dir / "cache") == 0);
  auto bad_size = run_morphflow(dir, {"cache", "gc", "--max-size", "lots", "--cache", cache_arg(dir)});
  CHECK(bad_size.exit_code == 1);
  CHECK(bad_size.err == "error: --max-size lots is not a size\nhelp: write e.g. 500M, 2G or a number of bytes\n");

  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  auto clear = run_morphflow(dir, {"cache", "clear", "--cache", cache_arg(dir)});
  CHECK(clear.exit_code == 0);
  CHECK(cache_entry_count(dir / "cache") == 0);
}

TEST_CASE("the demo runs twice on one folder and the second time everything is cached", "[cli]") {
  TempDir dir;
  const auto demo = (dir / "demo").string();
  auto first = run_morphflow(dir, {"demo", demo, "--cache", cache_arg(dir), "--threads", "2"});
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  for (const auto& [id, status] : report_statuses(dir / "demo/report.json")) CHECK(status == "ran");
  // the level-1 routine's summary: files for ParaView, the node error against the truth, the JR tables
  CHECK_THAT(first.out, Catch::Contains("  outputs/patient_mesh.vtu\n"));
  CHECK_THAT(first.out, Catch::Contains("node error against the known truth (4341 nodes): mean "));
  CHECK_THAT(first.out, Catch::Contains("\n  after repair  "));
  CHECK(fs::exists(dir / "demo/outputs/patient_mesh.feb"));
  auto second = run_morphflow(dir, {"demo", demo, "--cache", cache_arg(dir)});
  REQUIRE(second.exit_code == 0);
  const auto statuses = report_statuses(dir / "demo/report.json");
  CHECK_FALSE(statuses.empty());
  for (const auto& [id, status] : statuses) CHECK(status == "cached");
}

TEST_CASE("plugins load from --plugin and a wrong ABI is refused by the command line", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [8, 8, 8]}}\n"
                      "  m: {type: example.threshold, in: {image: p.image}, params: {level: 20}}\n");
  auto without = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet"});
  CHECK(without.exit_code == 2);
  auto with = run_morphflow(dir, {"--plugin", MF_EXAMPLE_PLUGIN, "run", g.string(), "--cache", cache_arg(dir), "--quiet"});
  INFO(with.err);
  CHECK(with.exit_code == 0);
  auto env = run_morphflow(dir, {"nodes", "example.threshold"}, {std::string("MORPHFLOW_PLUGIN_PATH=") + MF_EXAMPLE_PLUGIN});
  CHECK(env.exit_code == 0);
  CHECK(env.out.rfind("example.threshold (version 1)\n", 0) == 0);
  auto wrong = run_morphflow(dir, {"--plugin", MF_WRONG_ABI_PLUGIN, "nodes"});
  CHECK(wrong.exit_code == 1);
  CHECK(wrong.err == std::string("error: plugin ") + MF_WRONG_ABI_PLUGIN + " was built for plugin ABI " +
                         std::to_string(kPluginAbi + 100) + ", this morphflow has ABI " + std::to_string(kPluginAbi) + "\n"
                         "help: rebuild the plugin against this version of morphflow\n");
}

TEST_CASE("run on a missing graph file exits 2", "[cli]") {
  TempDir dir;
  const auto g = dir / "none.yaml";
  auto r = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir)});
  CHECK(r.exit_code == 2);
  CHECK(r.err == "error: " + g.string() + ": graph file '" + g.string() + "' does not exist\nhelp: check the path\n");
}

TEST_CASE("Ctrl-C cancels a run cleanly with exit code 130", "[cli]") {
  TempDir dir;
  // A phantom large enough to be still running when the signal arrives; it checks for cancellation
  // when its loop ends, and nothing downstream may start.
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  small: {type: image.phantom, params: {dims: [4, 4, 4]}}\n"
                      "  big: {type: image.phantom, params: {dims: [128, 128, 128], deform_mm: 2}}\n"
                      "  s: {type: image.smooth, in: {image: big.image}}\n"
                      "outputs:\n"
                      "  small: {from: small.image, path: out/small.mfv}\n"
                      "  big: {from: big.image, path: out/big.mfv}\n"
                      "  s: {from: s.smoothed, path: out/s.mfv}\n");
  pid_t pid = spawn({MF_MORPHFLOW_EXE, "run", g.string(), "--cache", cache_arg(dir), "--threads", "1", "--report",
                     (dir / "report.json").string()},
                    dir / "run.stdout", dir / "run.stderr");
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (read_file(dir / "run.stderr").find("start   big") == std::string::npos && Clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGINT);
  const int code = wait_exit(pid);
  const auto err = read_file(dir / "run.stderr");
  INFO(err);
  CHECK(code == 130);
  CHECK(err.find("cancelled: finished nodes are cached; run again to continue\n") != std::string::npos);
  const auto statuses = report_statuses(dir / "report.json");
  CHECK(statuses.at("big") == "skipped");
  CHECK(statuses.at("s") == "skipped");
  CHECK_FALSE(fs::exists(dir / "out/big.mfv"));
  CHECK_FALSE(fs::exists(dir / "out/s.mfv"));
  CHECK(temp_files_under(dir.path()).empty());
  CHECK(Cache(dir / "cache").verify(test_registry()).empty());
}

}  // namespace mf::test

namespace mf::test {

TEST_CASE("convert changes the format by extension and info describes the result", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  p: {type: image.phantom, params: {dims: [12, 10, 8], spacing_mm: 1.5}}\n"
                      "outputs:\n  img: {from: p.image, path: p.nii.gz}\n");
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", (dir / "cache").string(), "--quiet"}).exit_code == 0);
  auto c = run_morphflow(dir, {"convert", (dir / "p.nii.gz").string(), (dir / "p.mha").string()});
  CHECK(c.exit_code == 0);
  auto i = run_morphflow(dir, {"info", (dir / "p.mha").string()});
  CHECK(i.exit_code == 0);
  CHECK(i.out.find("dims: 12 x 10 x 8") != std::string::npos);
  CHECK(i.out.find("spacing: 1.5 x 1.5 x 1.5 mm") != std::string::npos);
}

TEST_CASE("info on a missing file and convert to a format that cannot hold the value fail with a fix", "[cli]") {
  TempDir dir;
  auto i = run_morphflow(dir, {"info", (dir / "absent.nii").string()});
  CHECK(i.exit_code == 1);
  CHECK(i.err.find("error: cannot open") != std::string::npos);
  CHECK(i.err.find("help: ") != std::string::npos);
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  p: {type: image.phantom, params: {dims: [6, 6, 6]}}\n"
                      "outputs:\n  img: {from: p.image, path: p.nii}\n");
  REQUIRE(run_morphflow(dir, {"run", g.string(), "--cache", (dir / "cache").string(), "--quiet"}).exit_code == 0);
  auto c = run_morphflow(dir, {"convert", (dir / "p.nii").string(), (dir / "p.vtu").string()});
  CHECK(c.exit_code == 1);
  CHECK(c.err.find("help: ") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "p.vtu"));
}

}  // namespace mf::test

// ---- files without extensions, warnings, full caches and memory that runs out ----

namespace mf::test {

namespace {

// morphflow under a bash resource limit, e.g. "ulimit -v 1000000" (KiB of address space) or
// "ulimit -f 16" (KiB per file; SIGXFSZ ignored, so that a write past it fails as on a full disk).
ProcessResult run_limited(const TempDir& dir, const std::string& limit, const std::vector<std::string>& args,
                          const std::string& name = "limited") {
  std::vector<std::string> full{"/bin/bash", "-c", "trap '' XFSZ; " + limit + " && exec \"$0\" \"$@\"", MF_MORPHFLOW_EXE};
  full.insert(full.end(), args.begin(), args.end());
  const fs::path out = dir / (name + ".stdout"), err = dir / (name + ".stderr");
  ProcessResult r;
  r.exit_code = wait_exit(spawn(full, out, err));
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// An address-space limit cannot be combined with AddressSanitizer's shadow memory.
bool address_sanitizer() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#endif
#endif
  return false;
}

// An image whose encoding announces `n` floats but holds none: decoding allocates them first.
class HollowImage final : public Value {
 public:
  explicit HollowImage(std::uint64_t n) : n_(n) {}
  std::string_view type_name() const override { return Image::kTypeName; }
  Digest digest() const override { return Hasher().str("hollow").u64(n_).finish(); }
  void encode(ByteWriter& out) const override {
    Grid g;
    g.encode(out);
    out.put(n_);
  }
  std::string summary() const override { return "hollow image"; }

 private:
  std::uint64_t n_;
};

// A .mfv image whose header says it decodes to `raw_size` bytes, `floats` of them voxels.
fs::path write_hollow_mfv(const fs::path& path, std::uint64_t floats, std::uint64_t raw_size) {
  write_value(HollowImage(floats), path);
  auto bytes = read_file(path);
  std::memcpy(&bytes[16 + 5], &raw_size, 8);  // PackedInfo::raw_size, after the 5-byte name "image"
  return write_file(path, bytes);
}

const char* kInvertedTetWithSet =
    "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 0, 1, 0\n4, 0, 0, 1\n"
    "*Element, type=C3D4\n1, 1, 3, 2, 4\n"
    "*Nset, nset=base\n1, 2, 3\n";

}  // namespace

TEST_CASE("run --input reads a symlink whose target has no extension (git-annex, DataLad) by its content", "[cli]") {
  TempDir dir;
  auto make = write_yaml(dir, "make.yaml",
                         "morphflow: 1\n"
                         "nodes:\n  p: {type: image.phantom, params: {dims: [10, 9, 8], seed: 2}}\n"
                         "outputs:\n  a: {from: p.image, path: a.nii.gz}\n  b: {from: p.image, path: b.nii}\n"
                         "  c: {from: p.image, path: c.mha}\n  d: {from: p.image, path: d.mfv}\n");
  REQUIRE(run_morphflow(dir, {"run", make.string(), "--cache", cache_arg(dir), "--quiet"}).exit_code == 0);
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\ninputs:\n  t1: {type: image}\n"
                      "nodes:\n  st: {type: image.stats, in: {image: t1}}\n");
  fs::create_directories(dir / "annex");
  std::vector<double> means;
  for (const char* name : {"a.nii.gz", "b.nii", "c.mha", "d.mfv"}) {
    INFO(name);
    // As git-annex's SHA256 backend stores it: a content key without extension, under a linked name.
    const fs::path object = dir / "annex" / (std::string("SHA256-s1--") + name[0]);
    fs::rename(dir / name, object);
    fs::create_symlink(object, dir / (std::string("sub-01_") + name));
    const auto report = dir / (std::string(name) + ".json");
    auto r = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--input",
                                 "t1=" + (dir / (std::string("sub-01_") + name)).string(), "--report", report.string()},
                           {}, name);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const json j = json::parse(read_file(report));
    CHECK(j.at("inputs").at(0).at("path") == object.string());
    means.push_back(j.at("nodes").at(0).at("scalars").at("stats.mean").at("value").get<double>());
  }
  CHECK(means[0] == Approx(means[1]));
  CHECK(means[0] == Approx(means[2]));
  CHECK(means[0] == Approx(means[3]));
  // Content that is no known format: refused at load time.
  write_file(dir / "annex" / "SHA256-s1--x", "neither an image nor a mesh");
  fs::create_symlink(dir / "annex" / "SHA256-s1--x", dir / "junk.nii.gz");
  auto junk = run_morphflow(dir, {"run", g.string(), "--cache", cache_arg(dir), "--input", "t1=" + (dir / "junk.nii.gz").string()});
  CHECK(junk.exit_code == 2);
  CHECK(junk.err.find("no reader for image files like 'SHA256-s1--x'") != std::string::npos);
}

TEST_CASE("info reads meshes and images without an extension by their content and names the formats otherwise", "[cli]") {
  TempDir dir;
  write_file(dir / "tet.inp", kInvertedTetWithSet);
  for (const char* ext : {".vtk", ".vtu"}) {
    INFO(ext);
    REQUIRE(run_morphflow(dir, {"convert", (dir / "tet.inp").string(), (dir / (std::string("tet") + ext)).string()}).exit_code == 0);
    fs::rename(dir / (std::string("tet") + ext), dir / (std::string("mesh_") + (ext + 1)));
    auto i = run_morphflow(dir, {"info", (dir / (std::string("mesh_") + (ext + 1))).string()});
    INFO(i.err);
    CHECK(i.exit_code == 0);
    CHECK(i.out.find(": mesh\n  nodes: 4\n  elements: 1 (1 tetra)\n") != std::string::npos);
  }
  write_file(dir / "unknown", "plain text");
  auto u = run_morphflow(dir, {"info", (dir / "unknown").string()});
  CHECK(u.exit_code == 1);
  CHECK(u.err == "error: no reader for '" + (dir / "unknown").string() +
                     "': neither its name nor its content is of a known format\n"
                     "help: readable extensions: .mfv .nii .nii.gz .mha .mhd .txt .vtu .vtk .node .elem .inp .feb .vtp .stl; "
                     "recognised by content whatever the name: .mfv, .nii/.nii.gz, .mha/.mhd, .txt, .vtu, .vtk, .vtp\n");
}

TEST_CASE("convert and info print the readers' and writers' warnings as warning lines", "[cli]") {
  TempDir dir;
  const auto inp = write_file(dir / "tet.inp", kInvertedTetWithSet);
  const std::string inverted = "warning: '" + inp.string() +
                               "': 1 of 1 elements are inverted or degenerate (a corner Jacobian <= 0), the first is "
                               "element 1 (1-based, in file order)\nhelp: check the element node order the file was "
                               "written with; morphflow keeps the elements as they are\n";
  auto i = run_morphflow(dir, {"info", inp.string()});
  CHECK(i.exit_code == 0);
  CHECK(i.err == inverted);
  auto c = run_morphflow(dir, {"convert", inp.string(), (dir / "tet.node").string()});
  CHECK(c.exit_code == 0);
  CHECK(c.err == inverted + "warning: '" + (dir / "tet.node").string() +
                     "': the mesh's node and element sets are not written (the format has no place for them)\n"
                     "help: write a .vtu to keep them\n");
}

TEST_CASE("a run on a full cache succeeds and says in its report and on stderr what was not stored", "[cli]") {
  TempDir dir;
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n  p: {type: image.phantom, params: {dims: [48, 48, 48]}}\n"
                      "  st: {type: image.stats, in: {image: p.image}}\n");
  REQUIRE(run_morphflow(dir, {"cache", "du", "--cache", cache_arg(dir)}).exit_code == 0);  // creates it
  const auto report = dir / "report.json";
  // Files of at most 16 KiB: the phantom's entry (hundreds of KiB) cannot be written, the report can.
  auto r = run_limited(dir, "ulimit -f 16", {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--report", report.string()});
  INFO(r.err);
  CHECK(r.exit_code == 0);
  const json j = json::parse(read_file(report));
  CHECK(j.at("ok") == true);
  std::map<std::string, json> nodes;
  for (const auto& n : j.at("nodes")) nodes[n.at("id").get<std::string>()] = n;
  CHECK(nodes.at("p").at("cache_write_failed") == true);
  CHECK(nodes.at("p").at("warnings").at(0).get<std::string>().rfind("result not cached: ", 0) == 0);
  CHECK(nodes.at("st").at("cache_write_failed") == false);
  REQUIRE(j.at("warnings").size() >= 1);
  const auto warning = j.at("warnings").at(0).get<std::string>();
  CHECK(warning.rfind("1 of 2 node results were not stored in the cache " + cache_arg(dir) + " (", 0) == 0);
  CHECK(r.err.find("warning: " + warning + "\n") != std::string::npos);
  CHECK(cache_entry_count(dir / "cache") == 1);
  CHECK(temp_files_under(dir / "cache").empty());
}

TEST_CASE("memory that runs out is reported with the node or file and the fix, never as std::bad_alloc", "[cli]") {
  if (address_sanitizer()) {
    WARN("skipped: an address-space limit cannot be combined with AddressSanitizer");
    return;
  }
  TempDir dir;
  const std::string limit = "ulimit -v 1000000";  // 1 GB of address space
  auto g = write_yaml(dir, "g.yaml", "morphflow: 1\nnodes:\n  p: {type: image.phantom, params: {dims: [1024, 1024, 1024]}}\n");
  auto node = run_limited(dir, limit, {"run", g.string(), "--cache", cache_arg(dir), "--quiet", "--threads", "1"}, "node");
  CHECK(node.exit_code == 1);
  CHECK(node.err ==
        "error: node 'p' (image.phantom) failed: memory ran out\n"
        "help: the node needs more memory than is free: check the sizes of its inputs and params, free memory, or run "
        "fewer nodes at once (--threads 1)\n");

  // 1.6 GB of voxels announced (within the machine's memory, beyond the limit): decoding allocates them.
  const auto big = write_hollow_mfv(dir / "big.mfv", 400'000'000, 2'000'000'000);
  const std::string file_help =
      "help: the file is damaged (a header asking for a huge size) or larger than the free memory: check it with "
      "`morphflow info`; --max-memory SIZE refuses oversized files up front with the size they ask for\n";
  auto info = run_limited(dir, limit, {"info", big.string()}, "info");
  CHECK(info.exit_code == 1);
  CHECK(info.err == "error: cannot read '" + big.string() + "': memory ran out\n" + file_help);

  auto gi = write_yaml(dir, "gi.yaml", "morphflow: 1\ninputs:\n  x: {type: image}\nnodes:\n  st: {type: image.stats, in: {image: x}}\n");
  auto input = run_limited(dir, limit, {"run", gi.string(), "--cache", cache_arg(dir), "--quiet", "--input", "x=" + big.string()}, "input");
  CHECK(input.exit_code == 1);
  CHECK(input.err == "error: node '(inputs)' (input) failed: cannot read input 'x' (" + big.string() + "): memory ran out\n" + file_help);

  auto capped = run_morphflow(dir, {"info", big.string(), "--max-memory", "1G"});
  CHECK(capped.exit_code == 1);
  CHECK(capped.err.rfind("error: '" + big.string() + "' (decoded image) needs 1.9 GiB of memory, more than the limit of 1.0 GiB\n", 0) == 0);
  for (const auto& r : {node, info, input, capped}) {
    CHECK(r.err.find("bad_alloc") == std::string::npos);
    CHECK(r.err.find("_M_") == std::string::npos);
  }
}

}  // namespace mf::test
