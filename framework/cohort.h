// Cohorts: one run of a graph per manifest row, outputs under DIR/<id>/, one shared cache; status,
// reruns of only what failed or changed, and one table of every subject's scalars.
#pragma once
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "framework/graph.h"
#include "framework/registry.h"

namespace mf {

/// One manifest row, resolved: the subject id, its graph input files and its param overrides.
struct CohortRow {
  std::string id;
  int line = 0;  ///< manifest line (1-based), for messages
  std::map<std::string, std::string> inputs;              ///< graph input name -> absolute path
  std::vector<std::pair<std::string, std::string>> sets;  ///< "node.param" -> value (from `set:` columns)
};

/// What `cohort run` decided, saved as DIR/cohort.json so that every task (a local worker, a Slurm array
/// task on another host) runs the same rows even if the manifest is edited meanwhile.
struct Cohort {
  std::filesystem::path dir, graph, manifest, cache;  ///< all absolute
  std::vector<std::string> plugins;
  std::vector<CohortRow> rows;
  int find(const std::string& id) const;  ///< row index or -1
};

/// Reads a manifest (CSV: an `id` column, one column per graph input with paths relative to the manifest,
/// optional `set:NODE.PARAM` columns) and checks every row against the graph. Throws GraphError listing
/// every problem with manifest line and column before anything runs.
std::vector<CohortRow> read_manifest(const Registry& registry, const std::filesystem::path& graph,
                                     const std::filesystem::path& manifest);

/// Builds the cohort of a manifest and saves DIR/cohort.json (atomically).
Cohort prepare_cohort(const Registry& registry, const std::filesystem::path& graph, const std::filesystem::path& manifest,
                      const std::filesystem::path& dir, const std::filesystem::path& cache,
                      const std::vector<std::string>& plugins);
/// Reads DIR/cohort.json.
Cohort load_cohort(const std::filesystem::path& dir);

/// Where a subject's files go: DIR/<id>/ with report.json, log.txt, status.json and the graph's outputs.
std::filesystem::path subject_dir(const Cohort& cohort, const CohortRow& row);
/// The row's overrides: its inputs, its `set:` params, and every graph output moved under subject_dir.
Overrides subject_overrides(const Registry& registry, const Cohort& cohort, const CohortRow& row);

enum class SubjectState { NotStarted, Running, Done, Failed };
const char* subject_state_name(SubjectState s);  ///< "not started" | "running" | "done" | "failed"

struct SubjectStatus {
  std::string id;
  SubjectState state = SubjectState::NotStarted;
  std::string failed_node, failed_type, error;  ///< for a failed subject (node empty: it failed to load)
  std::string host;
  int pid = 0;
  double started = 0;  ///< seconds since the epoch (a task's own clock)
  double seconds = 0;
  std::filesystem::path log;
};
/// Per subject, from DIR/<id>/status.json; a "running" subject whose process is gone from this host is failed.
std::vector<SubjectStatus> cohort_status(const Cohort& cohort);
/// `cohort status`: one line per subject, and the failing node and log of each failure.
std::string status_text(const std::vector<SubjectStatus>& statuses);

/// Which rows a (re)run must do: not done, or done but no longer cached (graph, params or inputs changed).
struct CohortPlan {
  std::vector<int> todo;                 ///< row indices
  std::vector<std::string> reasons;      ///< one per todo row: "failed", "not started", "node 'x' changed", ...
  std::vector<std::string> up_to_date;   ///< ids done and fully cached
  std::vector<std::string> running;      ///< ids whose process still runs (left alone)
};
CohortPlan plan_cohort(const Registry& registry, const Cohort& cohort);
/// "4 subjects: 1 to run (s3: failed), 3 up to date (cached)".
std::string plan_text(const Cohort& cohort, const CohortPlan& plan);

/// Runs one row in this process, as a local worker or a Slurm array task does: writes status.json
/// (running, then done or failed), log.txt and report.json under subject_dir. Returns the exit code
/// (0 done, 1 a node failed, 2 the graph did not load for this row, 130 cancelled).
int run_cohort_subject(const Registry& registry, const std::filesystem::path& dir, int row, int threads,
                       const std::atomic<bool>* cancel = nullptr);

/// Local execution: up to `jobs` child processes `exe cohort task DIR --index I --threads T` at once,
/// T = threads / jobs (at least 1). One failing child never stops the others.
struct LocalRunOptions {
  std::filesystem::path exe;  ///< the morphflow executable
  int jobs = 0;     ///< 0 = one per thread of the budget
  int threads = 0;  ///< total budget; 0 = all cores
  const std::atomic<bool>* cancel = nullptr;  ///< stop starting rows (running ones get the terminal's signal)
  std::function<void(const std::string&)> on_event;  ///< "s1 started", "s1 done in 3.2 s", "s3 failed: ..."
};
/// Returns the number of rows that did not finish done.
int run_cohort_local(const Cohort& cohort, const std::vector<int>& rows, const LocalRunOptions& options);

/// Submission to Slurm: a job array (one task per row, `--array=...%K`), each task `exe cohort task DIR`
/// against the shared cache, and a collect job that runs after it whatever its outcome (afterany).
struct SlurmOptions {
  std::filesystem::path exe;  ///< the morphflow executable, on a file system the compute nodes see
  std::string partition, time, mem;
  int cpus_per_task = 0;  ///< 0 = the cluster's default
  int max_parallel = 0;   ///< K in --array=...%K; 0 = no cap
  std::vector<std::string> sbatch_options;  ///< passed to sbatch verbatim (both jobs), e.g. --account=lab
};
struct SlurmSubmission {
  std::string array_job, collect_job;
  std::filesystem::path array_script, collect_script;
};
/// Row indices as a Slurm array spec: {0, 2, 3, 4, 7} -> "0,2-4,7".
std::string slurm_array_spec(const std::vector<int>& rows);
/// The batch scripts (pure, for tests and for people to read in DIR/slurm/).
std::string slurm_array_script(const Cohort& cohort, const std::vector<int>& rows, const SlurmOptions& options);
std::string slurm_collect_script(const Cohort& cohort, const SlurmOptions& options);
/// False when squeue says the job has ended (or is unknown to it); true while it is listed, or when
/// squeue is absent or does not answer (nothing known).
bool slurm_job_active(const std::string& job);
/// The array job of this cohort's last submission if squeue still lists it (queued or running), else "".
std::string active_slurm_job(const std::filesystem::path& dir);
/// Submits with the cluster's own sbatch (found on PATH; an error saying so if absent).
SlurmSubmission submit_cohort_slurm(const Cohort& cohort, const std::vector<int>& rows, const SlurmOptions& options);

/// Every scalar of every done subject; failures and missing subjects listed.
struct CohortTable {
  std::vector<std::string> columns;                              ///< "node.port.name" in first-seen order
  std::vector<std::string> ids;                                  ///< done subjects, in manifest order
  std::map<std::string, std::map<std::string, double>> values;   ///< id -> column -> value
  std::vector<SubjectStatus> failures;                           ///< failed, running or not started
};
CohortTable collect_cohort(const Cohort& cohort);
/// One row per done subject (full precision).
std::string cohort_csv(const CohortTable& table);
/// statistic (n, mean, sd, min, max) rows per column (full precision).
std::string cohort_summary_csv(const CohortTable& table);
/// The table to 4 significant digits, mean/sd/min/max rows under it, then the failures.
std::string cohort_markdown(const CohortTable& table);
/// Writes DIR/cohort.csv, DIR/cohort_summary.csv and DIR/cohort.md; returns the markdown.
std::string write_cohort_tables(const Cohort& cohort, const CohortTable& table);

}  // namespace mf
