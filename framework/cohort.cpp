// Cohort layout (DIR/cohort.json, DIR/<id>/), subject status, rerun planning, and one subject's run.
#include "framework/cohort.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/progress.h"
#include "framework/report.h"
#include "framework/run.h"

namespace mf {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return json();
  try {
    return json::parse(in);
  } catch (const std::exception&) {
    return json();  // half a file from a host that died mid-write cannot happen (atomic), but be tolerant
  }
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

fs::path status_path(const fs::path& subject) { return subject / "status.json"; }

void write_status(const fs::path& subject, const json& status) { write_text_file(status_path(subject), status.dump(1) + "\n"); }

}  // namespace

int Cohort::find(const std::string& id) const {
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].id == id) return static_cast<int>(i);
  return -1;
}

Cohort prepare_cohort(const Registry& registry, const fs::path& graph, const fs::path& manifest, const fs::path& dir,
                      const fs::path& cache, const std::vector<std::string>& plugins) {
  Cohort c;
  c.graph = fs::absolute(graph).lexically_normal();
  c.manifest = fs::absolute(manifest).lexically_normal();
  c.dir = fs::absolute(dir).lexically_normal();
  c.cache = fs::absolute(cache).lexically_normal();
  for (const auto& p : plugins) c.plugins.push_back(fs::absolute(p).string());
  c.rows = read_manifest(registry, c.graph, c.manifest);
  json j;
  j["morphflow_cohort"] = 1;
  j["graph"] = c.graph.string();
  j["manifest"] = c.manifest.string();
  j["cache"] = c.cache.string();
  j["plugins"] = c.plugins;
  j["rows"] = json::array();
  for (const auto& r : c.rows) {
    json sets = json::array();
    for (const auto& [k, v] : r.sets) sets.push_back({k, v});
    j["rows"].push_back({{"id", r.id}, {"line", r.line}, {"inputs", r.inputs}, {"sets", sets}});
  }
  std::error_code ec;
  fs::create_directories(c.dir, ec);
  if (ec) throw Error("cannot create the cohort folder " + c.dir.string() + ": " + ec.message(), "pass --out with a writable folder");
  write_text_file(c.dir / "cohort.json", j.dump(1) + "\n");
  return c;
}

Cohort load_cohort(const fs::path& dir) {
  const fs::path file = fs::absolute(dir) / "cohort.json";
  const json j = read_json(file);
  if (!j.is_object() || !j.contains("morphflow_cohort"))
    throw Error("'" + dir.string() + "' is not a cohort folder (no readable cohort.json)",
                "pass the --out folder of `morphflow cohort run`");
  Cohort c;
  try {
    c.dir = fs::absolute(dir).lexically_normal();
    c.graph = j.at("graph").get<std::string>();
    c.manifest = j.at("manifest").get<std::string>();
    c.cache = j.at("cache").get<std::string>();
    c.plugins = j.at("plugins").get<std::vector<std::string>>();
    for (const auto& r : j.at("rows")) {
      CohortRow row;
      row.id = r.at("id").get<std::string>();
      row.line = r.at("line").get<int>();
      row.inputs = r.at("inputs").get<std::map<std::string, std::string>>();
      for (const auto& s : r.at("sets")) row.sets.push_back({s.at(0).get<std::string>(), s.at(1).get<std::string>()});
      c.rows.push_back(std::move(row));
    }
  } catch (const std::exception& e) {
    throw Error(file.string() + " is damaged: " + e.what(), "run `morphflow cohort run` again to rewrite it");
  }
  return c;
}

fs::path subject_dir(const Cohort& cohort, const CohortRow& row) { return cohort.dir / row.id; }

Overrides subject_overrides(const Registry& registry, const Cohort& cohort, const CohortRow& row) {
  Overrides o;
  o.set = row.sets;
  o.inputs = row.inputs;
  // Where the graph would write each output, relative to the graph's folder, now under DIR/<id>/.
  const Pipeline pipe = load_pipeline(registry, cohort.graph, o);
  const fs::path graph_dir = pipe.graph_file.parent_path();
  for (const auto& out : pipe.outputs) {
    if (out.path.empty() || out.variant != pipe.variants.front()) continue;
    fs::path rel = out.path.lexically_relative(graph_dir);
    if (rel.empty() || *rel.begin() == "..") rel = out.path.filename();
    o.outputs[out.name] = (subject_dir(cohort, row) / rel).string();
  }
  return o;
}

const char* subject_state_name(SubjectState s) {
  switch (s) {
    case SubjectState::NotStarted: return "not started";
    case SubjectState::Running: return "running";
    case SubjectState::Done: return "done";
    case SubjectState::Failed: return "failed";
  }
  return "?";
}

std::vector<SubjectStatus> cohort_status(const Cohort& cohort) {
  std::vector<SubjectStatus> out;
  const std::string here = host_name();
  for (const auto& row : cohort.rows) {
    SubjectStatus s;
    s.id = row.id;
    s.log = subject_dir(cohort, row) / "log.txt";
    const json j = read_json(status_path(subject_dir(cohort, row)));
    if (j.is_object()) {
      const auto state = j.value("state", "");
      s.host = j.value("host", "");
      s.pid = j.value("pid", 0);
      s.seconds = j.value("seconds", 0.0);
      s.started = j.value("started", 0.0);
      s.failed_node = j.value("failed_node", "");
      s.failed_type = j.value("failed_type", "");
      s.error = j.value("error", "");
      if (state == "done") s.state = SubjectState::Done;
      else if (state == "failed") s.state = SubjectState::Failed;
      else if (state == "running") {
        s.state = SubjectState::Running;
        // A process that died without saying so (killed, out of memory, the node rebooted) on this host.
        if (s.host == here && s.pid > 0 && ::kill(s.pid, 0) != 0 && errno == ESRCH) {
          s.state = SubjectState::Failed;
          s.error = "the process (pid " + std::to_string(s.pid) + ") ended without finishing; see the log";
        } else if (const auto job = j.value("slurm_job", ""); !job.empty() && !slurm_job_active(job)) {
          // On another host: Slurm knows whether the task still runs (cancelled, out of time or memory).
          s.state = SubjectState::Failed;
          s.error = "its Slurm job " + job + " ended without finishing (cancelled, out of time or memory?); see the log and " +
                    (cohort.dir / "slurm").string();
        }
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::string status_text(const std::vector<SubjectStatus>& statuses) {
  std::size_t w = 2;
  std::map<SubjectState, int> counts;
  for (const auto& s : statuses) {
    w = std::max(w, s.id.size());
    ++counts[s.state];
  }
  std::ostringstream o;
  for (const auto& s : statuses) {
    const std::string state = subject_state_name(s.state);
    o << s.id << std::string(w + 2 - s.id.size(), ' ') << state << std::string(13 - state.size(), ' ');
    if (s.state == SubjectState::Done) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f s", s.seconds);
      o << buf;
    }
    if (s.state == SubjectState::Running) o << "on " << s.host << " (pid " << s.pid << ")";
    if (s.state == SubjectState::Failed) {
      if (!s.failed_node.empty()) o << "node '" << s.failed_node << "' (" << s.failed_type << "): ";
      o << s.error.substr(0, s.error.find('\n')) << "\n" << std::string(w + 2, ' ') << "log: " << s.log.string();
    }
    o << "\n";
  }
  o << statuses.size() << " subjects: " << counts[SubjectState::Done] << " done, " << counts[SubjectState::Failed] << " failed, "
    << counts[SubjectState::Running] << " running, " << counts[SubjectState::NotStarted] << " not started\n";
  return o.str();
}

CohortPlan plan_cohort(const Registry& registry, const Cohort& cohort) {
  CohortPlan plan;
  const auto statuses = cohort_status(cohort);
  Cache cache(cohort.cache);
  for (std::size_t i = 0; i < cohort.rows.size(); ++i) {
    const auto& s = statuses[i];
    auto todo = [&](std::string why) {
      plan.todo.push_back(static_cast<int>(i));
      plan.reasons.push_back(std::move(why));
    };
    if (s.state == SubjectState::Running) {
      plan.running.push_back(s.id);
      continue;
    }
    if (s.state != SubjectState::Done) {
      todo(subject_state_name(s.state));
      continue;
    }
    // Done before: still current only if every node's result is in the cache for today's graph, params
    // and input files, and every output file is there.
    try {
      const Overrides o = subject_overrides(registry, cohort, cohort.rows[i]);
      const Pipeline pipe = load_pipeline(registry, cohort.graph, o);
      std::string changed;
      for (const auto& line : plan_pipeline(registry, pipe, cache))
        if (line.status != "cached") {
          changed = "node '" + line.id + "' is not cached";
          break;
        }
      for (const auto& out : pipe.outputs)
        if (changed.empty() && !out.path.empty() && !fs::exists(out.path)) changed = "output " + out.path.string() + " is missing";
      if (changed.empty()) plan.up_to_date.push_back(s.id);
      else todo("changed: " + changed);
    } catch (const std::exception& e) {
      todo(std::string("changed: ") + e.what());
    }
  }
  return plan;
}

std::string plan_text(const Cohort& cohort, const CohortPlan& plan) {
  std::ostringstream o;
  o << cohort.rows.size() << " subjects: " << plan.todo.size() << " to run";
  const bool same = std::all_of(plan.reasons.begin(), plan.reasons.end(), [&](const std::string& r) { return r == plan.reasons.front(); });
  if (!plan.todo.empty() && plan.todo.size() == cohort.rows.size() && same) {
    if (plan.reasons.front() != "not started") o << " (all: " << plan.reasons.front() << ")";
  } else if (!plan.todo.empty()) {
    o << " (";
    for (std::size_t k = 0; k < plan.todo.size(); ++k) {
      if (k == 8) {
        o << ", ...";
        break;
      }
      o << (k ? ", " : "") << cohort.rows[plan.todo[k]].id << ": " << plan.reasons[k];
    }
    o << ")";
  }
  o << ", " << plan.up_to_date.size() << " up to date (cached, not run again)";
  if (!plan.running.empty()) o << ", " << plan.running.size() << " still running (left alone)";
  o << "\n";
  return o.str();
}

int run_cohort_subject(const Registry& registry, const fs::path& dir, int index, int threads, const std::atomic<bool>* cancel) {
  const Cohort cohort = load_cohort(dir);
  if (index < 0 || index >= static_cast<int>(cohort.rows.size()))
    throw Error("row " + std::to_string(index) + " is not in the cohort (it has " + std::to_string(cohort.rows.size()) + ")",
                "rows are numbered from 0 in manifest order");
  const auto& row = cohort.rows[index];
  const fs::path sub = subject_dir(cohort, row);
  fs::create_directories(sub);
  const auto t0 = std::chrono::steady_clock::now();
  json status{{"state", "running"}, {"host", host_name()}, {"pid", static_cast<int>(::getpid())},
              {"started", std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()}};
  if (const char* job = std::getenv("SLURM_JOB_ID")) status["slurm_job"] = job;  // this task's own job id
  write_status(sub, status);
  std::FILE* log = std::fopen((sub / "log.txt").c_str(), "w");
  if (!log) throw Error("cannot write " + (sub / "log.txt").string(), "check that the cohort folder is writable");
  std::fprintf(log, "morphflow %s: subject %s (row %d), graph %s, on %s\n", MORPHFLOW_VERSION, row.id.c_str(), index,
               cohort.graph.c_str(), host_name().c_str());
  int code = 0;
  status["state"] = "failed";
  try {
    const Overrides o = subject_overrides(registry, cohort, row);
    const Pipeline pipe = load_pipeline(registry, cohort.graph, o);
    Cache cache(cohort.cache);
    RunOptions opt;
    opt.threads = threads;
    opt.cancel = cancel;
    auto progress = make_terminal_progress(log, false);
    opt.progress = progress.get();
    const RunReport report = run_pipeline(registry, pipe, cache, opt);
    progress.reset();
    write_text_file(sub / "report.json", report_json(report));
    if (report.variants.size() > 1) {
      write_text_file(sub / "comparison.csv", comparison_csv(report));
      write_text_file(sub / "comparison.md", comparison_markdown(report));
    }
    std::fputs(report_table(report).c_str(), log);
    int cached = 0, ran = 0;
    for (const auto& n : report.nodes) {
      cached += n.status == NodeStatus::Cached;
      ran += n.status == NodeStatus::Ran;
      if (n.status == NodeStatus::Failed && !status.contains("failed_node")) {
        status["failed_node"] = n.id;
        status["failed_type"] = n.type;
        status["error"] = n.error;
        std::fprintf(log, "error: node '%s' (%s) failed: %s\n", n.id.c_str(), n.type.c_str(), n.error.c_str());
        if (!n.help.empty()) std::fprintf(log, "help: %s\n", n.help.c_str());
      }
    }
    status["cached_nodes"] = cached;
    status["ran_nodes"] = ran;
    for (const auto& out : report.outputs)
      if (out.status == "failed" && !status.contains("error")) status["error"] = "output " + out.name + ": " + out.error;
    if (report.cancelled) {
      status["error"] = "cancelled";
      code = 130;
    } else if (report.ok()) {
      status["state"] = "done";
    } else {
      if (!status.contains("error")) status["error"] = "the run did not finish";
      code = 1;
    }
  } catch (const GraphError& e) {
    status["error"] = e.what();
    std::fprintf(log, "%s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    status["error"] = e.what();
    std::fprintf(log, "error: %s\n", e.what());
    if (const auto* err = dynamic_cast<const Error*>(&e); err && !err->help().empty())
      std::fprintf(log, "help: %s\n", err->help().c_str());
    code = 1;
  }
  status["exit_code"] = code;
  status["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(log, "%s in %.2f s\n", status["state"].get<std::string>().c_str(), status["seconds"].get<double>());
  std::fclose(log);
  write_status(sub, status);
  return code;
}

}  // namespace mf
