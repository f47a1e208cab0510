// framework/cohort.cpp, cohort_local.cpp, cohort_collect.cpp through `morphflow cohort`: a four-subject
// cohort of generated images through tests/cohort/two_images.yaml, one subject broken.
#include "cohort_fixtures.h"

namespace mf::test {

namespace {

struct CohortDirs {
  fs::path out, cache;
};

ProcessResult cohort_run(const TempDir& dir, const fs::path& manifest, int jobs, const std::string& name = "run") {
  return run_morphflow(dir, {"cohort", "run", two_images_graph().string(), manifest.string(), "--out", (dir / "out").string(),
                             "--cache", (dir / "cache").string(), "--jobs", std::to_string(jobs), "--threads", "2"},
                       {}, name);
}

int count_ran(const fs::path& out, const std::vector<std::string>& ids, const std::string& node) {
  int n = 0;
  for (const auto& id : ids) n += subject_statuses(out, id).at(node) == "ran";
  return n;
}

}  // namespace

TEST_CASE("a local cohort runs every subject, reports the broken one with its node and log, and a rerun redoes only it",
          "[cohort][local]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  const auto out = dir / "out";
  auto first = cohort_run(dir, manifest, 2);
  INFO(first.out << first.err);
  CHECK(first.exit_code == 1);
  const auto lines = lines_of(first.out);
  REQUIRE_FALSE(lines.empty());
  CHECK(lines[0] == "4 subjects: 4 to run, 0 up to date (cached, not run again)");
  CHECK(first.out.find("s3 failed at node 'difference' (image.arith): input 'b' (12x16x16 @ 2x2x2 mm) is not on the grid of "
                       "input 'a' (16x16x16 @ 2x2x2 mm): the dims differ (log: " + (out / "s3/log.txt").string() + ")\n") !=
        std::string::npos);
  for (const auto* id : {"s1", "s2", "s4"}) {
    CHECK(read_json(out / id / "status.json").at("state") == "done");
    CHECK(fs::exists(out / id / "outputs/difference.nii.gz"));
  }
  const auto s3 = read_json(out / "s3/status.json");
  CHECK(s3.at("state") == "failed");
  CHECK(s3.at("failed_node") == "difference");
  CHECK(read_file(out / "s3/log.txt").find("error: node 'difference' (image.arith) failed: input 'b'") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "s3/outputs/difference.nii.gz"));

  // status: one line per subject, the failing node and the log.
  auto status = run_morphflow(dir, {"cohort", "status", out.string()}, {}, "status");
  CHECK(status.exit_code == 1);
  const auto st = lines_of(status.out);
  REQUIRE(st.size() == 6);
  CHECK(st[0].rfind("s1  done         ", 0) == 0);
  CHECK(st[2].rfind("s3  failed       node 'difference' (image.arith): input 'b' (12x16x16", 0) == 0);
  CHECK(st[3] == "    log: " + (out / "s3/log.txt").string());
  CHECK(st[5] == "4 subjects: 3 done, 1 failed, 0 running, 0 not started");

  // collect: three rows, their statistics, the failure listed.
  auto collect = run_morphflow(dir, {"cohort", "collect", out.string()}, {}, "collect");
  CHECK(collect.exit_code == 1);
  const auto csv = lines_of(read_file(out / "cohort.csv"));
  REQUIRE(csv.size() == 4);
  CHECK(csv[0].rfind("id,misfit.stats.", 0) == 0);
  CHECK(csv[1].rfind("s1,", 0) == 0);
  CHECK(csv[2].rfind("s2,", 0) == 0);
  CHECK(csv[3].rfind("s4,", 0) == 0);
  const auto md = read_file(out / "cohort.md");
  CHECK(md.rfind("3 subjects done, 1 not (listed below)\n", 0) == 0);
  CHECK(md.find("| **mean** |") != std::string::npos);
  CHECK(md.find("- s3: failed at node 'difference' (image.arith): input 'b'") != std::string::npos);
  const auto summary = lines_of(read_file(out / "cohort_summary.csv"));
  REQUIRE(summary.size() == 6);
  CHECK(summary[1].rfind("n,3,3,", 0) == 0);

  // Fix s3's image and run the same command: only s3 runs, and its fixed-image nodes come from the cache.
  const auto s1_pid = read_json(out / "s1/status.json").at("pid");
  write_phantom(dir / "data/m3.nii.gz", 3);
  auto second = cohort_run(dir, manifest, 2, "rerun");
  INFO(second.out << second.err);
  CHECK(second.exit_code == 0);
  CHECK(lines_of(second.out).at(0) == "4 subjects: 1 to run (s3: failed), 3 up to date (cached, not run again)");
  CHECK(read_json(out / "s1/status.json").at("pid") == s1_pid);
  const auto s3_nodes = subject_statuses(out, "s3");
  CHECK(s3_nodes.at("smooth_fixed") == "cached");
  CHECK(s3_nodes.at("fixed_stats") == "cached");
  CHECK(s3_nodes.at("difference") == "ran");
  CHECK(lines_of(read_file(out / "cohort.csv")).size() == 5);

  auto third = cohort_run(dir, manifest, 2, "third");
  CHECK(third.exit_code == 0);
  CHECK(lines_of(third.out).at(0) == "4 subjects: 0 to run, 4 up to date (cached, not run again)");
}

TEST_CASE("subjects share one cache: a step identical across the cohort is computed once", "[cohort][local]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  write_phantom(dir / "data/m3.nii.gz", 3);  // no broken subject here
  auto r = cohort_run(dir, manifest, 1);
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const std::vector<std::string> ids{"s1", "s2", "s3", "s4"};
  CHECK(count_ran(dir / "out", ids, "smooth_fixed") == 1);
  CHECK(count_ran(dir / "out", ids, "fixed_stats") == 1);
  CHECK(count_ran(dir / "out", ids, "smooth_moving") == 4);
}

TEST_CASE("a set: column gives each subject its own param, and changing one reruns only that subject's later nodes",
          "[cohort][local]") {
  TempDir dir;
  auto manifest = four_subjects(dir, ",set:smooth_moving.sigma_mm", {",1", ",2", ",3", ",4"});
  write_phantom(dir / "data/m3.nii.gz", 3);
  REQUIRE(cohort_run(dir, manifest, 2).exit_code == 0);
  for (int i = 1; i <= 4; ++i) {
    const auto report = read_json(dir / "out" / ("s" + std::to_string(i)) / "report.json");
    for (const auto& n : report.at("nodes"))
      if (n.at("id") == "smooth_moving") CHECK(n.at("params").at("sigma_mm") == std::to_string(i));
  }
  manifest = four_subjects(dir, ",set:smooth_moving.sigma_mm", {",1.5", ",2", ",3", ",4"});
  write_phantom(dir / "data/m3.nii.gz", 3);
  auto r = cohort_run(dir, manifest, 2, "changed");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(lines_of(r.out).at(0) ==
        "4 subjects: 1 to run (s1: changed: node 'smooth_moving' is not cached), 3 up to date (cached, not run again)");
  const auto s1 = subject_statuses(dir / "out", "s1");
  CHECK(s1 == std::map<std::string, std::string>{{"smooth_fixed", "cached"}, {"smooth_moving", "ran"}, {"difference", "ran"},
                                                  {"misfit", "ran"}, {"fixed_stats", "cached"}, {"moving_stats", "cached"}});
  // The same change for every subject is said once.
  manifest = four_subjects(dir, ",set:smooth_moving.sigma_mm", {",0.5", ",0.5", ",0.5", ",0.5"});
  write_phantom(dir / "data/m3.nii.gz", 3);
  auto all = cohort_run(dir, manifest, 2, "all");
  CHECK(all.exit_code == 0);
  CHECK(lines_of(all.out).at(0) ==
        "4 subjects: 4 to run (all: changed: node 'smooth_moving' is not cached), 0 up to date (cached, not run again)");
}

TEST_CASE("status says not started for a subject never run and failed for one whose process died", "[cohort][local]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  write_phantom(dir / "data/m3.nii.gz", 3);
  REQUIRE(cohort_run(dir, manifest, 2).exit_code == 0);
  // s2 "running" under a pid that no longer exists on this host; s4 never ran.
  const pid_t gone = spawn({"/bin/true"}, dir / "t.out", dir / "t.err");
  wait_exit(gone);
  auto s2 = read_json(dir / "out/s2/status.json");
  s2["state"] = "running";
  s2["pid"] = gone;
  write_file(dir / "out/s2/status.json", s2.dump());
  fs::remove_all(dir / "out/s4");
  const auto statuses = cohort_status(load_cohort(dir / "out"));
  REQUIRE(statuses.size() == 4);
  CHECK(statuses[0].state == SubjectState::Done);
  CHECK(statuses[1].state == SubjectState::Failed);
  CHECK(statuses[1].error == "the process (pid " + std::to_string(gone) + ") ended without finishing; see the log");
  CHECK(statuses[3].state == SubjectState::NotStarted);
  auto r = cohort_run(dir, manifest, 2, "again");
  CHECK(lines_of(r.out).at(0) == "4 subjects: 2 to run (s2: failed, s4: not started), 2 up to date (cached, not run again)");
  CHECK(r.exit_code == 0);
}

TEST_CASE("Slurm options without --slurm are refused before anything runs", "[cohort][local]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  auto r = run_morphflow(dir, {"cohort", "run", two_images_graph().string(), manifest.string(), "--out", (dir / "out").string(), "--cache",
                               (dir / "cache").string(), "--partition", "short"});
  CHECK(r.exit_code == 1);
  CHECK(r.err == "error: --partition, --time, --mem, --cpus-per-task, --max-parallel and --sbatch-option are for --slurm\n"
                 "help: add --slurm to submit to the cluster, or drop them to run on this machine (--jobs, --threads)\n");
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("collect computes n, mean, sample sd, min and max per scalar", "[cohort][collect]") {
  CohortTable t;
  t.columns = {"a.x", "a.y"};
  t.ids = {"p1", "p2", "p3"};
  t.values["p1"] = {{"a.x", 1.0}, {"a.y", 10.0}};
  t.values["p2"] = {{"a.x", 2.0}};
  t.values["p3"] = {{"a.x", 6.0}, {"a.y", 20.0}};
  CHECK(cohort_summary_csv(t) ==
        "statistic,a.x,a.y\n"
        "n,3,2\n"
        "mean,3,15\n"
        "sd,2.6457513110645907,7.0710678118654755\n"
        "min,1,10\n"
        "max,6,20\n");
  CHECK(cohort_csv(t) == "id,a.x,a.y\np1,1,10\np2,2,\np3,6,20\n");
  const auto md = cohort_markdown(t);
  CHECK(md.find("| **sd** | 2.646 | 7.071 |") != std::string::npos);
  CHECK(md.find("| p2 | 2 |  |") != std::string::npos);
}

}  // namespace mf::test
