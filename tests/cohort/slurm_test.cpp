// framework/cohort_slurm.cpp: the batch scripts, and a real single-node Slurm on localhost started by
// tests/cohort/slurm/local_slurm.sh (the tests skip with its reason when it cannot start here).
#include <cstdlib>

#include "cohort_fixtures.h"

namespace mf::test {

namespace {

const fs::path kScript = fs::path(MF_SOURCE_DIR) / "tests/cohort/slurm/local_slurm.sh";

// munged, slurmctld and slurmd for the whole test binary, stopped at exit.
class LocalSlurm {
 public:
  LocalSlurm() : state_(fs::temp_directory_path() / ("morphflow-slurm-" + std::to_string(::getpid()))) {
    fs::create_directories(state_);
    const int rc = wait_exit(spawn({"/bin/bash", kScript.string(), "start", state_.string()}, state_ / "start.out", state_ / "start.err"));
    const auto out = read_file(state_ / "start.out");
    if (rc == 0 && out.rfind("SLURM_CONF=", 0) == 0) conf_ = out.substr(0, out.find('\n'));
    else why_ = read_file(state_ / "start.err");
  }
  ~LocalSlurm() {
    wait_exit(spawn({"/bin/bash", kScript.string(), "stop", state_.string()}, state_ / "stop.out", state_ / "stop.err"));
    std::error_code ec;
    fs::remove_all(state_, ec);
  }
  bool up() const { return !conf_.empty(); }
  const std::string& why() const { return why_; }
  /// "SLURM_CONF=..." for the environment of child processes.
  const std::string& env() const { return conf_; }

 private:
  fs::path state_;
  std::string conf_, why_;
};

LocalSlurm& local_slurm() {
  static LocalSlurm s;
  return s;
}

// Waits (bounded) until squeue lists none of the jobs.
bool wait_for_jobs(const TempDir& dir, const std::vector<std::string>& jobs) {
  std::string list;
  for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
  const auto give_up = Clock::now() + std::chrono::minutes(3);
  while (Clock::now() < give_up) {
    const int rc = wait_exit(spawn({"/usr/bin/squeue", "-h", "-j", list, "-o", "%i"}, dir / "squeue.out", dir / "squeue.err",
                                   {local_slurm().env()}));
    if (rc == 0 && read_file(dir / "squeue.out").empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  return false;
}

// "submitted array job 12 (...) and collect job 13 (afterany:12)" -> {"12", "13"}.
std::vector<std::string> submitted_jobs(const std::string& out) {
  const auto a = out.find("submitted array job "), c = out.find(" and collect job ");
  if (a == std::string::npos || c == std::string::npos) return {};
  const auto array = out.substr(a + 20, out.find(' ', a + 20) - a - 20);
  const auto collect = out.substr(c + 17, out.find(' ', c + 17) - c - 17);
  return {array, collect};
}

Cohort two_row_cohort(const TempDir& dir) {
  Cohort c;
  c.dir = dir / "out";
  c.graph = two_images_graph();
  c.cache = dir / "cache";
  c.rows = {CohortRow{"a", 2, {}, {}}, CohortRow{"b", 3, {}, {}}};
  return c;
}

}  // namespace

TEST_CASE("rows become a compact Slurm array spec", "[cohort][slurm]") {
  CHECK(slurm_array_spec({0}) == "0");
  CHECK(slurm_array_spec({0, 1, 2, 3}) == "0-3");
  CHECK(slurm_array_spec({0, 2, 3, 4, 7, 9, 10}) == "0,2-4,7,9-10");
}

TEST_CASE("the array script carries the cap and the pass-through options and runs one row per task", "[cohort][slurm]") {
  TempDir dir;
  const auto c = two_row_cohort(dir);
  SlurmOptions o;
  o.exe = "/opt/morphflow/bin/morphflow";
  o.partition = "short";
  o.time = "0:30:00";
  o.mem = "4G";
  o.cpus_per_task = 4;
  o.max_parallel = 8;
  CHECK(slurm_array_script(c, {0, 1}, o) ==
        "#!/bin/bash\n"
        "# morphflow cohort " + c.dir.string() + ": one array task per manifest row (rows from 0).\n"
        "#SBATCH --job-name=morphflow-cohort\n"
        "#SBATCH --array=0-1%8\n"
        "#SBATCH --output=" + (c.dir / "slurm/%A_%a.out").string() + "\n"
        "#SBATCH --partition=short\n"
        "#SBATCH --time=0:30:00\n"
        "#SBATCH --mem=4G\n"
        "#SBATCH --cpus-per-task=4\n"
        "exec '/opt/morphflow/bin/morphflow' cohort task '" + c.dir.string() + "'\n");
  CHECK(slurm_collect_script(c, o) ==
        "#!/bin/bash\n"
        "# morphflow cohort " + c.dir.string() + ": the tables, once every array task has ended.\n"
        "#SBATCH --job-name=morphflow-collect\n"
        "#SBATCH --output=" + (c.dir / "slurm/collect_%j.out").string() + "\n"
        "#SBATCH --partition=short\n"
        "#SBATCH --cpus-per-task=1\n"
        "exec '/opt/morphflow/bin/morphflow' cohort collect '" + c.dir.string() + "'\n");
}

TEST_CASE("--slurm without sbatch on PATH says so", "[cohort][slurm]") {
  TempDir dir;
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir / "nothing-here").c_str(), 1);
  try {
    submit_cohort_slurm(two_row_cohort(dir), {0, 1}, {});
    FAIL("submitted without sbatch");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "--slurm: sbatch is not on PATH");
    CHECK(e.help() == "run on a Slurm login node (or `module load slurm` first); without --slurm the cohort runs on this machine");
  }
  ::setenv("PATH", saved.c_str(), 1);
}

TEST_CASE("a cohort through Slurm: three subjects succeed, the broken one is reported with its node, and a rerun redoes only it",
          "[cohort][slurm][daemons]") {
  if (!local_slurm().up()) {
    WARN("skipped: single-node Slurm could not start here: " << local_slurm().why());
    return;
  }
  TempDir dir;
  const auto manifest = four_subjects(dir);
  const auto out = dir / "out";
  const std::vector<std::string> run{"cohort", "run", two_images_graph().string(), manifest.string(), "--out", out.string(),
                                     "--cache", (dir / "cache").string(), "--slurm", "--max-parallel", "2",
                                     "--cpus-per-task", "1", "--time", "10", "--mem", "200M", "--partition", "debug",
                                     "--sbatch-option=--job-name=mf-test"};
  auto first = run_morphflow(dir, run, {local_slurm().env()}, "submit");
  INFO(first.out << first.err);
  REQUIRE(first.exit_code == 0);
  CHECK(first.out.find("4 subjects: 4 to run") == 0);
  CHECK(first.out.find("(4 tasks, --array=0-3%2)") != std::string::npos);
  const auto jobs = submitted_jobs(first.out);
  REQUIRE(jobs.size() == 2);
  REQUIRE(wait_for_jobs(dir, jobs));
  // What Slurm made of the options (the finished jobs stay listed for MinJobAge).
  wait_exit(spawn({"/usr/bin/scontrol", "show", "job", jobs[0]}, dir / "array.job", dir / "array.err", {local_slurm().env()}));
  const auto array = read_file(dir / "array.job");
  CHECK(array.find("JobName=mf-test") != std::string::npos);  // --sbatch-option wins over the script's name
  CHECK(array.find("Partition=debug") != std::string::npos);
  CHECK(array.find("TimeLimit=00:10:00") != std::string::npos);
  CHECK(array.find("ArrayTaskThrottle=2") != std::string::npos);
  CHECK(array.find("MinMemoryNode=200M") != std::string::npos);
  // afterany: the collect job started once the last array task had ended (ISO times compare as text).
  wait_exit(spawn({"/usr/bin/scontrol", "show", "job", jobs[1]}, dir / "collect.job", dir / "collect.err", {local_slurm().env()}));
  const auto times = [](const std::string& text, const std::string& key) {
    std::vector<std::string> out;
    for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) out.push_back(text.substr(at + key.size(), 19));
    return out;
  };
  const auto ends = times(array, " EndTime=");
  const auto starts = times(read_file(dir / "collect.job"), " StartTime=");
  REQUIRE(ends.size() == 4);
  REQUIRE(starts.size() == 1);
  CHECK(starts[0] >= *std::max_element(ends.begin(), ends.end()));

  const auto statuses = cohort_status(load_cohort(out));
  CHECK(statuses[0].state == SubjectState::Done);
  CHECK(statuses[1].state == SubjectState::Done);
  CHECK(statuses[3].state == SubjectState::Done);
  CHECK(statuses[2].state == SubjectState::Failed);
  CHECK(statuses[2].failed_node == "difference");
  CHECK(statuses[2].failed_type == "image.arith");
  // The collect job ran after the array: three rows, the failure listed.
  CHECK(lines_of(read_file(out / "cohort.csv")).size() == 4);
  CHECK(read_file(out / "cohort.md").find("- s3: failed at node 'difference' (image.arith)") != std::string::npos);

  // The task recorded its own Slurm job; one left "running" on another host after its job ended is failed.
  auto s4 = read_json(out / "s4/status.json");
  REQUIRE(s4.contains("slurm_job"));
  s4["state"] = "running";
  s4["host"] = "another-host";
  write_file(out / "s4/status.json", s4.dump());
  ::setenv("SLURM_CONF", local_slurm().env().substr(11).c_str(), 1);
  const auto gone = cohort_status(load_cohort(out));
  ::unsetenv("SLURM_CONF");
  CHECK(gone[3].state == SubjectState::Failed);
  CHECK(gone[3].error.rfind("its Slurm job " + s4["slurm_job"].get<std::string>() + " ended without finishing", 0) == 0);
  s4["state"] = "done";
  write_file(out / "s4/status.json", s4.dump());

  write_phantom(dir / "data/m3.nii.gz", 3);
  auto second = run_morphflow(dir, run, {local_slurm().env()}, "resubmit");
  INFO(second.out << second.err);
  REQUIRE(second.exit_code == 0);
  CHECK(second.out.rfind("4 subjects: 1 to run (s3: failed), 3 up to date (cached, not run again)\n", 0) == 0);
  CHECK(second.out.find("(1 task, --array=2%2)") != std::string::npos);
  const auto again = submitted_jobs(second.out);
  REQUIRE(again.size() == 2);
  REQUIRE(wait_for_jobs(dir, again));
  const auto s3 = subject_statuses(out, "s3");
  CHECK(s3.at("smooth_fixed") == "cached");
  CHECK(s3.at("difference") == "ran");
  CHECK(subject_statuses(out, "s1").at("smooth_moving") == "ran");  // s1's report is still the first run's
  CHECK(lines_of(read_file(out / "cohort.csv")).size() == 5);
}

}  // namespace mf::test
