// Shared by the framework tests: temp folders, YAML files, a registry with test-only nodes that record
// what they did, and running the morphflow executable as a child process.
#pragma once
#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/node_spec.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/register_all.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A fresh folder under the system temp folder, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "morphflow-test-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    path_ = fs::canonical(pattern);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& relative) const { return path_ / relative; }

 private:
  fs::path path_;
};

/// Writes `text` to `path` (creating parent folders) and returns the path.
inline fs::path write_file(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return path;
}

/// "FILE:LINE:COLUMN", as a diagnostic names a place in a graph file.
inline std::string where(const fs::path& g, int line, int column) {
  return g.string() + ":" + std::to_string(line) + ":" + std::to_string(column);
}

/// Writes a YAML graph into `dir` and returns its path.
inline fs::path write_yaml(const TempDir& dir, const std::string& name, const std::string& yaml) {
  return write_file(dir / name, yaml);
}

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Every file under `root` whose name contains ".tmp" (what an interrupted atomic write would leave).
inline std::vector<fs::path> temp_files_under(const fs::path& root) {
  std::vector<fs::path> out;
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path());
  return out;
}

/// Number of cache entry files (*.mfc, not temporaries) in a cache folder.
inline int cache_entry_count(const fs::path& cache_root) {
  int n = 0;
  if (!fs::exists(cache_root / "objects")) return 0;
  for (const auto& e : fs::recursive_directory_iterator(cache_root / "objects"))
    if (e.is_regular_file() && e.path().extension() == ".mfc" && e.path().filename().string()[0] != '.') ++n;
  return n;
}

// ---- what the test nodes record ----

/// Shared state of the test nodes, reset at the start of each test that uses them.
struct Trace {
  std::mutex mutex;
  std::map<std::string, int> runs;                 ///< tag -> number of run() calls
  std::vector<std::string> events;                 ///< "start:TAG" / "end:TAG" in the order they happened
  std::map<std::string, Clock::time_point> starts, ends;  ///< of test.sleep nodes, by tag
  std::atomic<int> total_runs{0};
  std::atomic<int> sleepers_started{0};
  std::atomic<bool> spinning{false};  ///< a test.spin node is inside its loop
  std::atomic<bool> release{false};   ///< lets test.spin nodes return without being cancelled
  std::weak_ptr<const Scalars> spare;  ///< the last test.pair node's `spare` output (guarded by mutex)
  bool spare_made = false;             ///< a test.pair node has run (guarded by mutex)
  int spare_alive = -1;                ///< 1 / 0: `spare` was / was not in memory when the last test.count began

  void reset() {
    std::lock_guard lock(mutex);
    runs.clear();
    events.clear();
    starts.clear();
    ends.clear();
    total_runs = 0;
    sleepers_started = 0;
    spinning = false;
    release = false;
    spare.reset();
    spare_made = false;
    spare_alive = -1;
  }
  void begin(const std::string& tag) {
    std::lock_guard lock(mutex);
    ++runs[tag];
    ++total_runs;
    events.push_back("start:" + tag);
  }
  void end(const std::string& tag) {
    std::lock_guard lock(mutex);
    events.push_back("end:" + tag);
  }
  int runs_of(const std::string& tag) {
    std::lock_guard lock(mutex);
    auto it = runs.find(tag);
    return it == runs.end() ? 0 : it->second;
  }
  /// Position of an event in `events`, or -1.
  int position(const std::string& event) {
    std::lock_guard lock(mutex);
    for (std::size_t i = 0; i < events.size(); ++i)
      if (events[i] == event) return static_cast<int>(i);
    return -1;
  }
};

inline Trace& trace() {
  static Trace t;
  return t;
}

// ---- test-only node types (all on `scalars`, so they need no images) ----

struct TestIn {
  std::shared_ptr<const Scalars> a, b;
};
struct TestOut {
  std::shared_ptr<const Scalars> out;
};

inline double input_value(const std::shared_ptr<const Scalars>& s) { return s ? s->get("value").value_or(0.0) : 0.0; }

inline std::shared_ptr<const Scalars> scalars_of(double value) {
  auto s = std::make_shared<Scalars>();
  s->set("value", value);
  return s;
}

/// test.count: out.value = value + a.value + b.value; counts its runs by tag. `salt` changes the key but
/// not the output (for early cutoff).
struct CountParams {
  double value = 1.0;
  std::string tag;
  int salt = 0;
};
inline TestOut count_run(const TestIn& in, const CountParams& p, const Context&) {
  trace().begin(p.tag);
  {
    std::lock_guard lock(trace().mutex);
    if (trace().spare_made) trace().spare_alive = trace().spare.expired() ? 0 : 1;
  }
  auto out = scalars_of(p.value + input_value(in.a) + input_value(in.b));
  trace().end(p.tag);
  return {out};
}

/// test.sleep: records its start and end time, optionally waits until `await_peers` sleepers have
/// started (bounded), then sleeps `ms`.
struct SleepParams {
  int ms = 50;
  std::string tag;
  int await_peers = 0;
};
inline TestOut sleep_run(const TestIn& in, const SleepParams& p, const Context&) {
  trace().begin(p.tag);
  {
    std::lock_guard lock(trace().mutex);
    trace().starts[p.tag] = Clock::now();
  }
  ++trace().sleepers_started;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (trace().sleepers_started < p.await_peers && Clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(p.ms));
  {
    std::lock_guard lock(trace().mutex);
    trace().ends[p.tag] = Clock::now();
  }
  trace().end(p.tag);
  return {scalars_of(input_value(in.a))};
}

/// test.fail: always throws; with `after_spin`, only once a test.spin node is running (bounded wait).
struct FailParams {
  std::string tag;
  bool after_spin = false;
};
inline TestOut fail_run(const TestIn&, const FailParams& p, const Context&) {
  trace().begin(p.tag);
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (p.after_spin && !trace().spinning && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  throw Error("deliberate failure", "this test node always fails");
}

/// test.spin: loops on ctx.check_cancelled() until cancelled, or until trace().release is set (bounded
/// at 60 s so that a broken cancellation fails the test instead of hanging it).
struct SpinParams {
  std::string tag;
};
inline TestOut spin_run(const TestIn& in, const SpinParams& p, const Context& ctx) {
  trace().begin(p.tag);
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  trace().spinning = true;
  while (!trace().release && Clock::now() < give_up) {
    ctx.check_cancelled();
    ctx.progress(0.5);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  trace().end(p.tag);
  return {scalars_of(input_value(in.a))};
}

/// test.pair: `kept` = value, `spare` = -value, remembered (weakly) in trace().spare.
struct PairOut {
  std::shared_ptr<const Scalars> kept, spare;
};
inline PairOut pair_run(const TestIn&, const CountParams& p, const Context&) {
  trace().begin(p.tag);
  auto spare = scalars_of(-p.value);
  {
    std::lock_guard lock(trace().mutex);
    trace().spare = spare;
    trace().spare_made = true;
  }
  trace().end(p.tag);
  return {scalars_of(p.value), spare};
}

inline NodeType count_node(int version = 1) {
  return NodeSpec<TestIn, TestOut, CountParams>("test.count", version)
      .doc("Test node: adds its inputs' values to `value` and counts its runs.")
      .optional_input("a", &TestIn::a, "first addend")
      .optional_input("b", &TestIn::b, "second addend")
      .output("out", &TestOut::out, "value = value + a.value + b.value")
      .param("value", &CountParams::value, "", in_range(-1000.0, 1000.0), "added to the inputs")
      .param("tag", &CountParams::tag, "", any_value(), "name under which runs are counted")
      .param("salt", &CountParams::salt, "", in_range(0, 100), "changes the key, not the output")
      .run(&count_run);
}

inline void register_test_nodes(Registry& r) {
  r.add(count_node());
  r.add(NodeSpec<TestIn, PairOut, CountParams>("test.pair", 1)
            .doc("Test node: two outputs, value and -value.")
            .optional_input("a", &TestIn::a, "ignored")
            .output("kept", &PairOut::kept, "value")
            .output("spare", &PairOut::spare, "-value")
            .param("value", &CountParams::value, "", in_range(-1000.0, 1000.0), "the outputs' value")
            .param("tag", &CountParams::tag, "", any_value(), "name under which runs are counted")
            .param("salt", &CountParams::salt, "", in_range(0, 100), "changes the key, not the output")
            .run(&pair_run));
  r.add(NodeSpec<TestIn, TestOut, SleepParams>("test.sleep", 1)
            .doc("Test node: records when it started and ended.")
            .optional_input("a", &TestIn::a, "passed through")
            .output("out", &TestOut::out, "a's value")
            .param("ms", &SleepParams::ms, "ms", in_range(0, 10000), "how long to sleep")
            .param("tag", &SleepParams::tag, "", any_value(), "name of the recorded interval")
            .param("await_peers", &SleepParams::await_peers, "", in_range(0, 100), "sleepers to wait for first")
            .run(&sleep_run));
  r.add(NodeSpec<TestIn, TestOut, FailParams>("test.fail", 1)
            .doc("Test node: always fails.")
            .optional_input("a", &TestIn::a, "ignored")
            .output("out", &TestOut::out, "never produced")
            .param("tag", &FailParams::tag, "", any_value(), "name under which runs are counted")
            .param("after_spin", &FailParams::after_spin, "", any_value(), "fail only once a test.spin node runs")
            .run(&fail_run));
  r.add(NodeSpec<TestIn, TestOut, SpinParams>("test.spin", 1)
            .doc("Test node: runs until cancelled.")
            .optional_input("a", &TestIn::a, "passed through")
            .output("out", &TestOut::out, "a's value")
            .param("tag", &SpinParams::tag, "", any_value(), "name under which runs are counted")
            .run(&spin_run));
}

/// The built-in registry plus the test nodes (built in place: the native readers refer to it).
inline const Registry& test_registry() {
  static Registry registry;
  static const bool filled = [] {
    register_builtin(registry);
    register_test_nodes(registry);
    return true;
  }();
  (void)filled;
  return registry;
}

/// Writes a value with the registry's writer for the path's extension (e.g. ".mfv").
inline void write_value(const Value& value, const fs::path& path) {
  const FileWriter* w = test_registry().writer_for(std::string(value.type_name()), path);
  if (!w) throw std::runtime_error("no writer for " + path.string());
  w->write(value, path);
}

inline ValuePtr read_value(const std::string& type, const fs::path& path) {
  const FileReader* r = test_registry().reader_for(type, path);
  if (!r) throw std::runtime_error("no reader for " + path.string());
  return r->read(path, {});
}

/// An image on an n0 x n1 x n2 grid with 1 mm voxels, filled by f(i, j, k).
template <class F>
std::shared_ptr<Image> make_image(std::int64_t n0, std::int64_t n1, std::int64_t n2, F f) {
  Grid g;
  g.dims = {n0, n1, n2};
  auto img = std::make_shared<Image>(g);
  for (std::int64_t k = 0; k < n2; ++k)
    for (std::int64_t j = 0; j < n1; ++j)
      for (std::int64_t i = 0; i < n0; ++i) img->data[g.index(i, j, k)] = static_cast<float>(f(i, j, k));
  return img;
}

// ---- loading and running ----

/// The diagnostics of loading a graph that must fail (fails the test if it loads).
inline std::vector<Diagnostic> load_errors(const fs::path& graph, const Overrides& overrides = {}) {
  try {
    load_pipeline(test_registry(), graph, overrides);
  } catch (const GraphError& e) {
    return e.diagnostics();
  }
  FAIL("the graph loaded without errors: " << graph.string());
  return {};
}

/// The single diagnostic of a graph with exactly one problem.
inline Diagnostic only_error(const fs::path& graph, const Overrides& overrides = {}) {
  auto diags = load_errors(graph, overrides);
  INFO(GraphError(diags).what());
  REQUIRE(diags.size() == 1);
  return diags.front();
}

struct Run {
  Pipeline pipeline;
  RunReport report;
};

inline Run run_graph(const fs::path& graph, const fs::path& cache_dir, const RunOptions& options = {},
                     const Overrides& overrides = {}) {
  Run r;
  r.pipeline = load_pipeline(test_registry(), graph, overrides);
  Cache cache(cache_dir);
  r.report = run_pipeline(test_registry(), r.pipeline, cache, options);
  return r;
}

/// The record of node `id` (in `variant` when given). Fails the test when absent.
inline const NodeRecord& record_of(const RunReport& report, const std::string& id, const std::string& variant = {}) {
  for (const auto& n : report.nodes)
    if (n.id == id && (variant.empty() || std::count(n.variants.begin(), n.variants.end(), variant))) return n;
  FAIL("no record of node '" << id << "'" << (variant.empty() ? "" : " in variant " + variant));
  throw std::logic_error("unreachable");
}

inline std::string status_of(const RunReport& report, const std::string& id, const std::string& variant = {}) {
  return status_name(record_of(report, id, variant).status);
}

/// "id=status" of every node, in report order, for readable failure messages.
inline std::string statuses(const RunReport& report) {
  std::string s;
  for (const auto& n : report.nodes)
    s += (s.empty() ? "" : " ") + n.id + "=" + status_name(n.status) + (n.note.empty() ? "" : "(" + n.note + ")") +
         (n.error.empty() ? "" : "[" + n.error + "]");
  return s;
}

inline int count_status(const RunReport& report, NodeStatus status) {
  int n = 0;
  for (const auto& r : report.nodes) n += r.status == status;
  return n;
}

// ---- child processes ----

struct ProcessResult {
  int exit_code = -1;
  std::string out, err;
};

/// Starts `args` (args[0] = executable) with stdout/stderr redirected to files; `env` entries
/// ("NAME=value") are added to the environment. Returns the child's pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& out_file, const fs::path& err_file,
                   const std::vector<std::string>& env = {}) {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
  for (const auto& e : env) env_strings.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string out_s = out_file.string(), err_s = err_file.string();
  pid_t pid = ::fork();
  if (pid == 0) {
    int o = ::open(out_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = ::open(err_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  if (pid < 0) throw std::runtime_error("fork failed");
  return pid;
}

/// Waits for a child; its exit code, or 128 + signal.
inline int wait_exit(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

/// Runs the morphflow executable with `args` in `dir` (its output files go there too).
inline ProcessResult run_morphflow(const TempDir& dir, const std::vector<std::string>& args,
                                   const std::vector<std::string>& env = {}, const std::string& name = "mf") {
  std::vector<std::string> full{MF_MORPHFLOW_EXE};
  full.insert(full.end(), args.begin(), args.end());
  const fs::path out = dir / (name + ".stdout"), err = dir / (name + ".stderr");
  ProcessResult r;
  r.exit_code = wait_exit(spawn(full, out, err, env));
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace mf::test
