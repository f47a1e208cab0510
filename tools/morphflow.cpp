// The morphflow command line: argument parsing and printing only; the work is in framework/ and nodes/.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "framework/allocation_error.h"
#include "framework/cache.h"
#include "framework/cohort.h"
#include "framework/graph.h"
#include "framework/html_report.h"
#include "framework/memory_limit.h"
#include "framework/plugin.h"
#include "framework/progress.h"
#include "framework/registry.h"
#include "framework/report.h"
#include "framework/run.h"
#include "nodes/demo/demo.h"
#include "nodes/io/convert.h"
#include "nodes/register_all.h"
#include "tools/huge_pages.h"
#include "tools/previews.h"

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_cancel{false};

void on_sigint(int) {
  g_cancel = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

struct Common {
  std::string cache_dir;
  std::vector<std::string> plugins;
  std::vector<std::string> sets, inputs, outputs, sweeps;
  std::string report;
  std::string compare;
  std::string html;
  int threads = 0;
  bool keep_going = false;
  bool quiet = false;
};

std::pair<std::string, std::string> split_assign(const std::string& text, const char* flag) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw mf::Error(std::string(flag) + " " + text + ": expected NAME=VALUE", std::string("write ") + flag + " name=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

mf::Overrides overrides_of(const Common& c) {
  mf::Overrides o;
  for (const auto& s : c.sets) o.set.push_back(split_assign(s, "--set"));
  for (const auto& s : c.inputs) o.inputs.insert(split_assign(s, "--input"));
  for (const auto& s : c.outputs) o.outputs.insert(split_assign(s, "--output"));
  for (const auto& s : c.sweeps) o.sweeps.push_back(split_assign(s, "--sweep"));
  return o;
}

void load_registry(mf::Registry& reg, const Common& c) {
  mf::register_builtin(reg);
  mf::load_plugins_from_env(reg);
  for (const auto& p : c.plugins) mf::load_plugin(reg, p);
}

// What readers and writers have to say outside a run (`convert`, `info`): their warnings, on stderr.
class StderrWarnings final : public mf::Context {
 public:
  void log(std::string_view message) const override { std::cerr << message << "\n" << std::flush; }
};

int print_error(const mf::Error& e) {
  std::cerr << "error: " << e.what() << "\n";
  if (!e.help().empty()) std::cerr << "help: " << e.help() << "\n";
  return 1;
}

fs::path cache_dir_of(const Common& c) { return c.cache_dir.empty() ? mf::default_cache_dir() : fs::path(c.cache_dir); }

void write_html(const mf::Registry& reg, const mf::RunReport& report, const mf::Cache& cache, const fs::path& path) {
  const mf::Previews previews = mf::builtin_previews();
  mf::HtmlOptions o;
  o.registry = &reg;
  o.cache = &cache;
  o.previews = &previews;
  mf::write_text_file(path, mf::report_html(report, o));
}

// The cohort page, and each done subject's own page beside its report.json (the cohort page links them).
void write_cohort_html(const mf::Registry& reg, const mf::Cohort& cohort, const mf::CohortTable& table, const fs::path& path) {
  const mf::Previews previews = mf::builtin_previews();
  mf::Cache cache(cohort.cache);
  mf::HtmlOptions o;
  o.registry = &reg;
  o.cache = &cache;
  o.previews = &previews;
  for (const auto& id : table.ids)
    mf::write_text_file(cohort.dir / id / "report.html", mf::report_html(mf::read_report(cohort.dir / id / "report.json"), o));
  mf::write_text_file(path, mf::cohort_html(cohort, table, o));
}

int run_graph(const mf::Registry& reg, const fs::path& graph, const Common& c, mf::RunReport* out = nullptr) {
  mf::Pipeline pipe = mf::load_pipeline(reg, graph, overrides_of(c));
  mf::Cache cache(cache_dir_of(c));
  std::signal(SIGINT, on_sigint);
  mf::RunOptions opt;
  opt.threads = c.threads;
  opt.keep_going = c.keep_going;
  opt.cancel = &g_cancel;
  auto progress = c.quiet ? nullptr : mf::make_terminal_progress(stderr, isatty(STDERR_FILENO));
  opt.progress = progress.get();
  mf::RunReport report = mf::run_pipeline(reg, pipe, cache, opt);
  progress.reset();
  std::signal(SIGINT, SIG_DFL);
  if (!c.quiet) std::cout << mf::report_table(report);
  if (!c.report.empty()) mf::write_text_file(c.report, mf::report_json(report));
  if (!c.html.empty()) write_html(reg, report, cache, c.html);
  if (pipe.variants.size() > 1) {
    fs::path prefix = !c.compare.empty() ? fs::path(c.compare)
                      : !c.report.empty() ? fs::path(c.report).replace_extension("").concat(".comparison")
                                          : fs::path("comparison");
    mf::write_text_file(fs::path(prefix).concat(".csv"), mf::comparison_csv(report));
    mf::write_text_file(fs::path(prefix).concat(".md"), mf::comparison_markdown(report));
    if (!c.quiet) std::cout << "comparison: " << prefix.string() << ".csv, " << prefix.string() << ".md\n" << mf::comparison_markdown(report);
  }
  for (const auto& w : report.warnings) std::cerr << "warning: " << w << "\n";
  if (out) *out = report;
  for (const auto& n : report.nodes)
    if (n.status == mf::NodeStatus::Failed) {
      std::cerr << "error: node '" << n.id << "' (" << n.type << ") failed: " << n.error << "\n";
      if (!n.help.empty()) std::cerr << "help: " << n.help << "\n";
    }
  if (report.cancelled) {
    std::cerr << "cancelled: finished nodes are cached; run again to continue\n";
    return 130;
  }
  return report.ok() ? 0 : 1;
}

struct CohortArgs {
  std::string graph, manifest, dir;
  int jobs = 0;  // 0 = one per core of the thread budget (measured: docs/cohorts.md)
  int index = -1;
  bool slurm = false;
  mf::SlurmOptions sl;
};

fs::path self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw mf::Error("cannot find the morphflow executable (/proc/self/exe): " + ec.message());
  return p;
}

void on_event(const std::string& line) { std::cout << line << "\n" << std::flush; }

int cohort_run(const mf::Registry& reg, const CohortArgs& a, const Common& c) {
  const auto& sl = a.sl;
  if (!a.slurm && (!sl.partition.empty() || !sl.time.empty() || !sl.mem.empty() || sl.cpus_per_task > 0 || sl.max_parallel > 0 ||
                   !sl.sbatch_options.empty()))
    throw mf::Error("--partition, --time, --mem, --cpus-per-task, --max-parallel and --sbatch-option are for --slurm",
                    "add --slurm to submit to the cluster, or drop them to run on this machine (--jobs, --threads)");
  // An array of an earlier --slurm submission still queued or running would do its rows a second time.
  if (const auto job = mf::active_slurm_job(a.dir); !job.empty())
    throw mf::Error("the cohort's Slurm array job " + job + " is still queued or running",
                    "wait for it (morphflow cohort status " + a.dir + ") or cancel it (scancel " + job + ")");
  const mf::Cohort cohort = mf::prepare_cohort(reg, a.graph, a.manifest, a.dir, cache_dir_of(c), c.plugins);
  const mf::CohortPlan plan = mf::plan_cohort(reg, cohort);
  std::cout << mf::plan_text(cohort, plan) << std::flush;
  if (a.slurm) {
    if (plan.todo.empty()) return 0;
    mf::SlurmOptions o = a.sl;
    o.exe = self_exe();
    std::vector<int> rows = plan.todo;
    std::sort(rows.begin(), rows.end());
    const auto sub = mf::submit_cohort_slurm(cohort, rows, o);
    std::cout << "submitted array job " << sub.array_job << " (" << rows.size() << (rows.size() == 1 ? " task" : " tasks") << ", --array="
              << mf::slurm_array_spec(rows) << (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "")
              << ") and collect job " << sub.collect_job << " (afterany:" << sub.array_job << ")\n"
              << "scripts: " << sub.array_script.string() << ", " << sub.collect_script.string() << "\n"
              << "follow with: morphflow cohort status " << cohort.dir.string() << "\n";
    return 0;
  }
  std::signal(SIGINT, on_sigint);
  mf::LocalRunOptions opt;
  opt.exe = self_exe();
  opt.jobs = a.jobs;
  opt.threads = c.threads;
  opt.cancel = &g_cancel;
  if (!c.quiet) opt.on_event = on_event;
  const int not_done = plan.todo.empty() ? 0 : mf::run_cohort_local(cohort, plan.todo, opt);
  std::signal(SIGINT, SIG_DFL);
  const auto md = mf::write_cohort_tables(cohort, mf::collect_cohort(cohort));
  std::cout << mf::status_text(mf::cohort_status(cohort));
  std::cout << "tables: " << (cohort.dir / "cohort.csv").string() << ", " << (cohort.dir / "cohort.md").string() << "\n";
  if (g_cancel) {
    std::cerr << "cancelled: finished subjects and nodes are kept; run the same command again to continue\n";
    return 130;
  }
  return not_done == 0 && plan.running.empty() ? 0 : 1;
}

int cohort_task(mf::Registry& reg, const CohortArgs& a, const Common& c) {
  int index = a.index;
  if (index < 0)
    if (const char* t = std::getenv("SLURM_ARRAY_TASK_ID")) index = std::atoi(t);
  if (index < 0) throw mf::Error("cohort task: no row given", "pass --index N, or run it as a Slurm array task");
  int threads = c.threads;
  if (threads == 0)
    if (const char* t = std::getenv("SLURM_CPUS_PER_TASK")) threads = std::atoi(t);
  for (const auto& p : mf::load_cohort(a.dir).plugins) mf::load_plugin(reg, p);
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);  // Slurm's scancel and time limit: stop cleanly, keep what finished
  return mf::run_cohort_subject(reg, a.dir, index, threads, &g_cancel);
}

void add_overrides(CLI::App* app, Common& c) {
  app->add_option("--set", c.sets, "override a param: NODE.PARAM=VALUE")->take_all()->allow_extra_args(false);
  app->add_option("--input", c.inputs, "graph input file: NAME=PATH")->allow_extra_args(false);
  app->add_option("--output", c.outputs, "graph output file: NAME=PATH")->allow_extra_args(false);
  app->add_option("--sweep", c.sweeps, "run one variant per value: NODE.PARAM=V1,V2,...")->allow_extra_args(false);
}

}  // namespace

int main(int argc, char** argv) {
  mf::tools::reexec_with_huge_pages(argv);
  CLI::App app{"morphflow: patient-specific finite-element meshes from medical images, as YAML dataflow graphs"};
  app.require_subcommand(1);
  // `morphflow run GRAPH --cache DIR`: options of the main command are accepted after the subcommand too.
  app.fallthrough();
  Common c;
  app.add_option("--cache", c.cache_dir, "cache folder (default $MORPHFLOW_CACHE or ~/.cache/morphflow)");
  app.add_option("--plugin", c.plugins, "load a node plugin (.so); also $MORPHFLOW_PLUGIN_PATH")->allow_extra_args(false);
  std::string max_memory;
  app.add_option("--max-memory", max_memory,
                 "largest allocation a file may ask for, e.g. 8G (default: the machine's available memory)");
  app.set_version_flag("--version", MORPHFLOW_VERSION);

  std::string graph;
  auto* run = app.add_subcommand("run", "run a graph; cached nodes are not recomputed");
  run->add_option("graph", graph, "graph YAML file")->required();
  add_overrides(run, c);
  run->add_option("--report", c.report, "write the JSON run report here");
  run->add_option("--html", c.html, "write the HTML report here (one self-contained file)");
  run->add_option("--compare", c.compare, "prefix of the variant comparison tables (.csv and .md)");
  run->add_option("--threads", c.threads, "thread budget (default: all cores)")->check(CLI::NonNegativeNumber);
  run->add_flag("--keep-going", c.keep_going, "let independent branches finish after a node fails");
  run->add_flag("--quiet", c.quiet, "no progress display or table");

  auto* plan = app.add_subcommand("plan", "show what `run` would compute and why");
  plan->add_option("graph", graph, "graph YAML file")->required();
  add_overrides(plan, c);

  std::string dot_report;
  auto* dot = app.add_subcommand("dot", "print the graph as Graphviz DOT");
  dot->add_option("graph", graph, "graph YAML file")->required();
  dot->add_option("--report", dot_report, "colour nodes by the statuses in this run report");
  add_overrides(dot, c);

  std::string node_type;
  bool json = false;
  auto* nodes = app.add_subcommand("nodes", "list node types, or describe one");
  nodes->add_option("type", node_type, "node type id");
  nodes->add_flag("--json", json, "the whole registry as JSON");

  auto* cache_cmd = app.add_subcommand("cache", "inspect and manage the cache");
  cache_cmd->require_subcommand(1);
  auto* cache_ls = cache_cmd->add_subcommand("ls", "list entries");
  auto* cache_du = cache_cmd->add_subcommand("du", "total size");
  auto* cache_verify = cache_cmd->add_subcommand("verify", "check every entry, remove damaged ones");
  std::string max_size;
  auto* cache_gc = cache_cmd->add_subcommand("gc", "remove least recently used entries");
  cache_gc->add_option("--max-size", max_size, "size to shrink to, e.g. 2G")->required();
  auto* cache_clear = cache_cmd->add_subcommand("clear", "remove everything");

  std::string demo_dir = "morphflow-demo";
  auto* demo = app.add_subcommand("demo", "generate an atlas mesh and a patient, and run the level-1 routine (graphs/demo.yaml)");
  demo->add_option("dir", demo_dir, "folder for inputs, outputs and report.json");
  demo->add_option("--threads", c.threads, "thread budget (default: all cores)");

  std::string convert_in, convert_out;
  double scale = 1.0;
  auto* convert = app.add_subcommand("convert", "convert an image or mesh between formats (by extension)");
  convert->add_option("in", convert_in, "input file")->required();
  convert->add_option("out", convert_out, "output file; its extension picks the format")->required();
  convert->add_option("--scale", scale, "multiply every length, e.g. 1000 for a mesh in metres -> mm");

  std::string info_file;
  auto* info = app.add_subcommand("info", "summarise an image or mesh file");
  info->add_option("file", info_file, "image or mesh file")->required();

  CohortArgs ca;
  auto* cohort = app.add_subcommand("cohort", "run a graph for every subject of a manifest, sharing one cache");
  cohort->require_subcommand(1);
  auto* cohort_run_cmd = cohort->add_subcommand("run", "run (or rerun what failed or changed) every manifest row");
  cohort_run_cmd->add_option("graph", ca.graph, "graph YAML file")->required();
  cohort_run_cmd->add_option("manifest", ca.manifest, "CSV: id, one column per graph input, optional set:NODE.PARAM")->required();
  cohort_run_cmd->add_option("--out", ca.dir, "cohort folder: DIR/<id>/ per subject, tables in DIR")->required();
  cohort_run_cmd->add_option("--jobs", ca.jobs, "subjects run at once, the thread budget split between them (default: one per core)")
      ->check(CLI::PositiveNumber);
  cohort_run_cmd->add_option("--threads", c.threads, "total thread budget (default: all cores)")->check(CLI::NonNegativeNumber);
  cohort_run_cmd->add_flag("--quiet", c.quiet, "print only the summary");
  cohort_run_cmd->add_flag("--slurm", ca.slurm, "submit a Slurm job array (one task per subject) and a collect job");
  cohort_run_cmd->add_option("--partition", ca.sl.partition, "--slurm: sbatch --partition");
  cohort_run_cmd->add_option("--time", ca.sl.time, "--slurm: sbatch --time per subject, e.g. 1:00:00");
  cohort_run_cmd->add_option("--mem", ca.sl.mem, "--slurm: sbatch --mem per subject, e.g. 8G");
  cohort_run_cmd->add_option("--cpus-per-task", ca.sl.cpus_per_task, "--slurm: sbatch --cpus-per-task (the task's thread budget)")
      ->check(CLI::PositiveNumber);
  cohort_run_cmd->add_option("--max-parallel", ca.sl.max_parallel, "--slurm: at most K tasks at once (--array=...%K)")
      ->check(CLI::PositiveNumber);
  cohort_run_cmd->add_option("--sbatch-option", ca.sl.sbatch_options, "--slurm: extra sbatch option, e.g. --sbatch-option=--account=lab")
      ->allow_extra_args(false);
  auto* cohort_status_cmd = cohort->add_subcommand("status", "per subject: done, failed (node and log), running, not started");
  cohort_status_cmd->add_option("dir", ca.dir, "cohort folder")->required();
  auto* cohort_collect_cmd = cohort->add_subcommand("collect", "one table (csv, md) of every scalar per subject, failures listed");
  cohort_collect_cmd->add_option("dir", ca.dir, "cohort folder")->required();
  cohort_collect_cmd->add_option("--html", c.html, "also write the cohort's HTML page here (and DIR/<id>/report.html)");
  std::string report_in, report_out;
  auto* report_cmd = app.add_subcommand("report", "render a run report (JSON) as one self-contained HTML page");
  report_cmd->add_option("report", report_in, "the JSON of `morphflow run --report`")->required();
  report_cmd->add_option("-o,--output", report_out, "the HTML file to write")->required();
  auto* cohort_task_cmd = cohort->add_subcommand("task", "run one row (what local workers and Slurm array tasks call)");
  cohort_task_cmd->group("");  // internal
  cohort_task_cmd->add_option("dir", ca.dir, "cohort folder")->required();
  cohort_task_cmd->add_option("--index", ca.index, "row, from 0 (default $SLURM_ARRAY_TASK_ID)");
  cohort_task_cmd->add_option("--threads", c.threads, "thread budget (default $SLURM_CPUS_PER_TASK, else all cores)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (!max_memory.empty()) {
      auto limit = mf::parse_size(max_memory);
      if (!limit || *limit == 0)
        throw mf::Error("--max-memory " + max_memory + " is not a size", "write e.g. 500M, 8G or a number of bytes");
      mf::set_max_memory(*limit);
    }
    mf::Registry reg;
    load_registry(reg, c);
    if (*run) return run_graph(reg, graph, c);
    if (*cohort_run_cmd) return cohort_run(reg, ca, c);
    if (*report_cmd) {
      mf::Cache cache(cache_dir_of(c));
      write_html(reg, mf::read_report(report_in), cache, report_out);
      std::cout << "wrote " << report_out << "\n";
      return 0;
    }
    if (*cohort_task_cmd) return cohort_task(reg, ca, c);
    if (*cohort_status_cmd) {
      const auto st = mf::cohort_status(mf::load_cohort(ca.dir));
      std::cout << mf::status_text(st);
      if (const auto job = mf::active_slurm_job(ca.dir); !job.empty())
        std::cout << "Slurm array job " << job << " is queued or running (squeue -j " << job << "); not started = queued\n";
      return std::all_of(st.begin(), st.end(), [](const mf::SubjectStatus& s) { return s.state == mf::SubjectState::Done; }) ? 0 : 1;
    }
    if (*cohort_collect_cmd) {
      const auto co = mf::load_cohort(ca.dir);
      const auto table = mf::collect_cohort(co);
      std::cout << mf::write_cohort_tables(co, table) << "tables: " << (co.dir / "cohort.csv").string() << ", "
                << (co.dir / "cohort_summary.csv").string() << ", " << (co.dir / "cohort.md").string() << "\n";
      if (!c.html.empty()) {
        write_cohort_html(reg, co, table, c.html);
        std::cout << "html: " << c.html << "\n";
      }
      return table.failures.empty() ? 0 : 1;
    }
    if (*demo) {
      fs::path g = mf::prepare_demo(demo_dir);
      c.report = (fs::path(demo_dir) / "report.json").string();
      mf::RunReport report;
      int rc = run_graph(reg, g, c, &report);
      if (rc == 0) std::cout << mf::demo_summary(reg, mf::Cache(cache_dir_of(c)), report, demo_dir);
      std::cout << "demo: inputs, outputs and report.json are in " << fs::absolute(demo_dir).string() << "\n";
      return rc;
    }
    if (*convert) {
      mf::nodes::io::convert_file(reg, convert_in, convert_out, scale, StderrWarnings());
      std::cout << "wrote " << convert_out << "\n";
      return 0;
    }
    if (*info) {
      std::cout << mf::nodes::io::describe_file(reg, info_file, StderrWarnings());
      return 0;
    }
    if (*plan) {
      auto pipe = mf::load_pipeline(reg, graph, overrides_of(c));
      mf::Cache cache(cache_dir_of(c));
      for (const auto& l : mf::plan_pipeline(reg, pipe, cache))
        std::cout << (l.status == "cached" ? "cached " : l.status == "run" ? "run    " : "maybe  ") << l.id << " (" << l.type << ")"
                  << (l.reason.empty() ? "" : ": " + l.reason) << "\n";
      for (const auto& line : mf::plan_outputs(pipe)) std::cout << line << "\n";
      return 0;
    }
    if (*dot) {
      auto pipe = mf::load_pipeline(reg, graph, overrides_of(c));
      std::cout << mf::pipeline_dot(pipe, dot_report.empty() ? std::map<std::string, std::string>{} : mf::read_report_statuses(dot_report));
      return 0;
    }
    if (*nodes) {
      if (json) std::cout << mf::registry_json(reg);
      else if (node_type.empty()) std::cout << mf::describe_registry(reg);
      else if (const auto* t = reg.find(node_type)) std::cout << mf::describe_node(*t);
      else {
        std::vector<std::string> ids;
        for (const auto& [id, t] : reg.nodes()) ids.push_back(id);
        auto near = mf::Registry::nearest(node_type, ids);
        throw mf::Error("unknown node type '" + node_type + "'", near.empty() ? "run `morphflow nodes` to list them" : "did you mean '" + near + "'?");
      }
      return 0;
    }
    if (*cache_cmd) {
      mf::Cache cache(cache_dir_of(c));
      if (*cache_ls) {
        for (const auto& e : cache.list()) {
          std::cout << e.key.hex() << "  " << mf::format_size(e.file_size) << "  " << e.node_type << " v" << e.node_version;
          for (const auto& o : e.outputs) std::cout << "  " << o.name << ":" << o.type;
          std::cout << "\n";
        }
      } else if (*cache_du) {
        std::uint64_t total = 0;
        auto entries = cache.list();
        for (const auto& e : entries) total += e.file_size;
        std::cout << entries.size() << " entries, " << mf::format_size(total) << " in " << cache.root().string() << "\n";
      } else if (*cache_verify) {
        auto bad = cache.verify(reg);
        for (const auto& b : bad) std::cout << "removed " << b << "\n";
        std::cout << (bad.empty() ? "all entries intact\n" : std::to_string(bad.size()) + " damaged entries removed\n");
        return bad.empty() ? 0 : 1;
      } else if (*cache_gc) {
        auto limit = mf::parse_size(max_size);
        if (!limit) throw mf::Error("--max-size " + max_size + " is not a size", "write e.g. 500M, 2G or a number of bytes");
        std::cout << "freed " << mf::format_size(cache.gc(*limit)) << "\n";
      } else if (*cache_clear) {
        cache.clear();
        std::cout << "cleared " << cache.root().string() << "\n";
      }
      return 0;
    }
  } catch (const mf::GraphError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const mf::Error& e) {
    return print_error(e);
  } catch (const std::exception& e) {
    // Memory that ran out or an impossible size outside a node: say so and for which file.
    const std::string subject = *info      ? "cannot read '" + info_file + "'"
                                : *convert ? "cannot convert '" + convert_in + "' to '" + convert_out + "'"
                                : graph.empty() ? std::string() : "cannot process '" + graph + "'";
    if (auto a = mf::allocation_error(e, subject, mf::AllocationSite::File)) return print_error(*a);
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
