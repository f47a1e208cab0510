// Local cohort execution: one child process per row (`morphflow cohort task`), at most `jobs` at once.
// Processes, not threads: a subject that crashes or runs out of memory takes only itself down, and a
// local run does exactly what a Slurm array task does.
#include "framework/cohort.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <map>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "framework/error.h"

extern char** environ;

namespace mf {

namespace fs = std::filesystem;

namespace {

pid_t spawn_task(const LocalRunOptions& opt, const Cohort& cohort, int row, int threads) {
  const fs::path sub = subject_dir(cohort, cohort.rows[row]);
  fs::create_directories(sub);
  // What the task prints outside its log (a crash, a message before the log opens).
  const std::string out = (sub / "task.out").string();
  std::vector<std::string> args{opt.exe.string(), "cohort", "task", cohort.dir.string(), "--index", std::to_string(row),
                                "--threads", std::to_string(threads)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, opt.exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw Error("cannot start " + opt.exe.string() + ": " + std::strerror(rc), "check that the morphflow executable exists");
  return pid;
}

}  // namespace

int run_cohort_local(const Cohort& cohort, const std::vector<int>& rows, const LocalRunOptions& opt) {
  const int budget = opt.threads > 0 ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  // Default: one subject per thread of the budget (subjects in parallel beat one subject's nodes in
  // parallel: docs/cohorts.md); with fewer subjects than threads each gets a larger share.
  const int wanted = opt.jobs > 0 ? opt.jobs : budget;
  const int jobs = std::max(1, std::min<int>(wanted, static_cast<int>(rows.size())));
  const int threads = std::max(1, budget / jobs);
  auto say = [&](const std::string& s) {
    if (opt.on_event) opt.on_event(s);
  };
  std::map<pid_t, int> running;
  std::size_t next = 0;
  int not_done = 0;
  while (next < rows.size() || !running.empty()) {
    const bool cancelled = opt.cancel && opt.cancel->load();
    while (!cancelled && next < rows.size() && static_cast<int>(running.size()) < jobs) {
      const int row = rows[next++];
      try {
        running[spawn_task(opt, cohort, row, threads)] = row;
        say(cohort.rows[row].id + " started");
      } catch (const std::exception& e) {
        ++not_done;
        say(cohort.rows[row].id + " failed: " + e.what());
      }
    }
    if (cancelled) not_done += static_cast<int>(rows.size() - next), next = rows.size();
    if (running.empty()) break;
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;  // no children left (should not happen while `running` is not empty)
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    const int row = it->second;
    running.erase(it);
    const auto st = cohort_status(cohort);
    const auto& s = st[row];
    if (s.state == SubjectState::Done) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f", s.seconds);
      say(s.id + " done in " + buf + " s");
      continue;
    }
    ++not_done;
    std::string why = s.error.substr(0, s.error.find('\n'));
    if (WIFSIGNALED(wstatus)) why = std::string("killed by signal ") + strsignal(WTERMSIG(wstatus));
    else if (s.state == SubjectState::Running || s.state == SubjectState::NotStarted)
      why = "exited with code " + std::to_string(WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1) + " without finishing";
    say(s.id + " failed" + (s.failed_node.empty() ? "" : " at node '" + s.failed_node + "' (" + s.failed_type + ")") + ": " + why +
        " (log: " + s.log.string() + ")");
  }
  return not_done;
}

}  // namespace mf
