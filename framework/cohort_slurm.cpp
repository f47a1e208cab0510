// Cohorts on Slurm: a job array of `morphflow cohort task` and a dependent collect job, submitted with
// the cluster's own sbatch; no daemon of ours. What each task does is run_cohort_subject, as locally.
#include "framework/cohort.h"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "framework/error.h"
#include "framework/report.h"

extern char** environ;

namespace mf {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Single-quoted for bash: the paths go into a script.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string find_on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');) {
    if (d.empty()) continue;
    const fs::path p = fs::path(d) / exe;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

struct Captured {
  int exit_code = -1;
  std::string out, err;
};

// Runs a program and captures its stdout and stderr (through files: sbatch output is small).
Captured run_capture(const std::vector<std::string>& args, const fs::path& scratch) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  const std::string out = (scratch / ".sbatch.out").string(), err = (scratch / ".sbatch.err").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  Captured c;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    c.err = std::strerror(rc);
    return c;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  auto slurp = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  c.out = slurp(out);
  c.err = slurp(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return c;
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// sbatch --parsable prints "JOBID" or "JOBID;CLUSTER".
std::string submit(const std::string& sbatch, std::vector<std::string> args, const fs::path& script, const fs::path& scratch) {
  args.insert(args.begin(), {sbatch, "--parsable"});
  args.push_back(script.string());
  const auto r = run_capture(args, scratch);
  const std::string id = trim(r.out.substr(0, r.out.find(';')));
  if (r.exit_code != 0 || id.empty())
    throw Error("sbatch refused " + script.string() + ": " + trim(r.err.empty() ? r.out : r.err),
                "check the partition, time, memory and extra options (sbatch's message above)");
  return id;
}

fs::path slurm_dir(const Cohort& cohort) { return cohort.dir / "slurm"; }

}  // namespace

std::string slurm_array_spec(const std::vector<int>& rows) {
  std::string spec;
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    while (j + 1 < rows.size() && rows[j + 1] == rows[j] + 1) ++j;
    spec += (spec.empty() ? "" : ",") + std::to_string(rows[i]);
    if (j > i) spec += "-" + std::to_string(rows[j]);
    i = j + 1;
  }
  return spec;
}

std::string slurm_array_script(const Cohort& cohort, const std::vector<int>& rows, const SlurmOptions& o) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# morphflow cohort " << cohort.dir.string() << ": one array task per manifest row (rows from 0).\n"
    << "#SBATCH --job-name=morphflow-cohort\n"
    << "#SBATCH --array=" << slurm_array_spec(rows) << (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") << "\n"
    << "#SBATCH --output=" << (slurm_dir(cohort) / "%A_%a.out").string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (!o.mem.empty()) s << "#SBATCH --mem=" << o.mem << "\n";
  if (o.cpus_per_task > 0) s << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  // The row comes from SLURM_ARRAY_TASK_ID, the thread budget from SLURM_CPUS_PER_TASK.
  s << "exec " << quoted(o.exe.string()) << " cohort task " << quoted(cohort.dir.string()) << "\n";
  return s.str();
}

std::string slurm_collect_script(const Cohort& cohort, const SlurmOptions& o) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# morphflow cohort " << cohort.dir.string() << ": the tables, once every array task has ended.\n"
    << "#SBATCH --job-name=morphflow-collect\n"
    << "#SBATCH --output=" << (slurm_dir(cohort) / "collect_%j.out").string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "#SBATCH --cpus-per-task=1\n"
    << "exec " << quoted(o.exe.string()) << " cohort collect " << quoted(cohort.dir.string()) << "\n";
  return s.str();
}

bool slurm_job_active(const std::string& job) {
  const std::string squeue = find_on_path("squeue");
  if (squeue.empty() || job.empty()) return true;
  const auto q = run_capture({squeue, "-h", "-j", job, "-o", "%i"}, fs::temp_directory_path());
  if (q.exit_code == 0) return !trim(q.out).empty();
  return q.err.find("Invalid job id") == std::string::npos;  // purged: ended long ago; else no answer
}

std::string active_slurm_job(const fs::path& cohort_dir) {
  const fs::path dir = fs::absolute(cohort_dir) / "slurm";
  std::ifstream in(dir / "submission.json");
  if (!in) return {};
  json previous;
  try {
    previous = json::parse(in);
  } catch (const std::exception&) {
    return {};
  }
  const std::string squeue = find_on_path("squeue");
  if (squeue.empty() || !previous.contains("array_job")) return {};
  const auto job = previous["array_job"].get<std::string>();
  const auto q = run_capture({squeue, "-h", "-j", job, "-o", "%i"}, dir);
  return q.exit_code == 0 && !trim(q.out).empty() ? job : std::string();
}

SlurmSubmission submit_cohort_slurm(const Cohort& cohort, const std::vector<int>& rows, const SlurmOptions& o) {
  const std::string sbatch = find_on_path("sbatch");
  if (sbatch.empty())
    throw Error("--slurm: sbatch is not on PATH",
                "run on a Slurm login node (or `module load slurm` first); without --slurm the cohort runs on this machine");
  if (rows.empty()) throw Error("--slurm: no subject to run", "every subject is up to date");
  const fs::path dir = slurm_dir(cohort);
  fs::create_directories(dir);
  SlurmSubmission sub;
  std::vector<std::string> common = o.sbatch_options;
  sub.array_script = dir / "array.sh";
  sub.collect_script = dir / "collect.sh";
  write_text_file(sub.array_script, slurm_array_script(cohort, rows, o));
  write_text_file(sub.collect_script, slurm_collect_script(cohort, o));
  sub.array_job = submit(sbatch, common, sub.array_script, dir);
  std::vector<std::string> after = common;
  after.push_back("--dependency=afterany:" + sub.array_job);
  sub.collect_job = submit(sbatch, after, sub.collect_script, dir);
  json record{{"array_job", sub.array_job}, {"collect_job", sub.collect_job}, {"array", slurm_array_spec(rows)}};
  write_text_file(dir / "submission.json", record.dump(1) + "\n");
  return sub;
}

}  // namespace mf
