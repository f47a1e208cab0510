// Running a pipeline: scheduling on TBB, cache lookups by content key, early cutoff, cancellation.
#pragma once
#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "framework/cache.h"
#include "framework/graph.h"

namespace mf {

enum class NodeStatus { Pending, Ran, Cached, Failed, Skipped };
const char* status_name(NodeStatus s);

/// What happened to one instance.
struct NodeRecord {
  std::string id, type;
  int version = 0;
  std::vector<std::string> variants;
  NodeStatus status = NodeStatus::Pending;
  double started = 0;  ///< seconds from the start of the run to when this node was taken up
  double seconds = 0;
  Digest key;
  std::string error, help, note;
  std::vector<std::pair<std::string, std::string>> params;  ///< name -> canonical text (bound ones resolved)
  std::vector<std::pair<std::string, Digest>> inputs;       ///< port -> digest (connected ports only)
  std::vector<std::pair<std::string, std::string>> sources;  ///< port -> "node.port" or the graph input's name
  std::vector<std::string> output_names, output_types;       ///< by output port
  std::vector<Digest> outputs;
  std::vector<std::string> summaries;  ///< one line per output, e.g. "image 64x64x64 @ 2x2x2 mm, range [0, 152]"
  std::vector<NamedNumber> numbers;  ///< "port.name" -> value, from outputs that expose numbers
  /// What the node logged as "warning: ..." (without that prefix), and "result not cached: ..." when its
  /// outputs could not be stored (then cache_write_failed is set: the next run computes it again).
  std::vector<std::string> warnings;
  bool cache_write_failed = false;
};

/// A graph input file; warnings are those its reader gave when it was read in this run (an input whose
/// digest was remembered and whose value no node needed is not read).
struct InputRecord {
  std::string name, path;
  std::vector<std::string> warnings;
};

struct OutputRecord {
  std::string name, variant, path;
  std::string status;  ///< written | unchanged | failed | skipped
  std::string error;
  Digest digest;
  std::vector<std::string> warnings;  ///< from the writer, e.g. data the format cannot hold
};

struct RunReport {
  std::string graph_file;
  std::vector<std::string> variants;
  std::map<std::string, std::string> better;  ///< the graph's 'better:' (scalar name -> higher | lower)
  std::vector<InputRecord> inputs;
  std::vector<NodeRecord> nodes;
  std::vector<OutputRecord> outputs;
  /// About the run as a whole, e.g. results that could not be stored because the cache is full or
  /// read-only. Each warning is "WHAT" or "WHAT\nhelp: HOW".
  std::vector<std::string> warnings;
  double total_seconds = 0;
  std::uint64_t peak_memory_bytes = 0;
  bool cancelled = false;
  bool ok() const;
};

/// Receives live events (from worker threads; implementations synchronise).
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void started(const std::string& id, const std::string& type) {}
  virtual void progress(const std::string& id, double fraction) {}
  virtual void log(const std::string& id, const std::string& message) {}
  virtual void finished(const NodeRecord& record) {}
};

struct RunOptions {
  int threads = 0;                        ///< 0 = all cores
  bool keep_going = false;                ///< let independent branches finish after a failure
  const std::atomic<bool>* cancel = nullptr;  ///< set by a signal handler
  ProgressSink* progress = nullptr;
};

/// Runs every instance not already cached, writes the graph outputs, records the run for `plan`.
RunReport run_pipeline(const Registry& registry, const Pipeline& pipeline, const Cache& cache, const RunOptions& options);

/// One line of `morphflow plan`.
struct PlanLine {
  std::string id, type, status;  ///< cached | run | maybe (depends on an upstream that runs)
  std::string reason;
};
/// What run_pipeline would do and why, compared with the last run of the same graph in this cache.
std::vector<PlanLine> plan_pipeline(const Registry& registry, const Pipeline& pipeline, const Cache& cache);

/// The cache key: H("morphflow-cache-v1", type id, version, each param (name, kind, canonical bytes) in
/// declaration order, each input digest in port order; an empty digest = an absent optional input).
/// Never paths, node ids, run ids or thread counts.
Digest node_key(const NodeType& type, const std::vector<ParamValue>& params, const std::vector<Digest>& inputs);

/// Content digest of a graph input file, memoised on (path, size, mtime_ns, inode) in the cache.
/// Sets `value` when it had to read the file; the reader's warnings go to `ctx`.
Digest input_digest(const Registry& registry, const Cache& cache, const InputSlot& input, ValuePtr* value,
                    const Context& ctx);

}  // namespace mf
