// The executor: per instance, key = H(type, version, params, input digests); a hit loads lazily, a miss
// runs the pure node function and stores its outputs atomically. Identical outputs give identical
// digests, so consumers of a rebuilt-but-unchanged value hit the cache (early cutoff).
#include "framework/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <set>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "framework/allocation_error.h"
#include "framework/run_record.h"

namespace mf {

const char* status_name(NodeStatus s) {
  switch (s) {
    case NodeStatus::Pending: return "pending";
    case NodeStatus::Ran: return "ran";
    case NodeStatus::Cached: return "cached";
    case NodeStatus::Failed: return "failed";
    case NodeStatus::Skipped: return "skipped";
  }
  return "?";
}

bool RunReport::ok() const {
  if (cancelled) return false;
  for (const auto& n : nodes)
    if (n.status == NodeStatus::Failed || n.status == NodeStatus::Skipped) return false;
  for (const auto& o : outputs)
    if (o.status == "failed" || o.status == "skipped") return false;
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

// A value known by digest; loaded on first use (from the cache, a file, or a recomputation).
struct Slot {
  Digest digest;
  std::mutex mutex;
  ValuePtr value;
  std::function<ValuePtr()> load;
  std::atomic<int> consumers{0};  // instances (and graph outputs) still to read it
  ValuePtr get() {
    std::lock_guard lock(mutex);
    if (!value) value = load();
    return value;
  }
  // Drops the in-memory value once its last consumer is done; it can be loaded again from its source.
  void release() {
    if (--consumers > 0) return;
    std::lock_guard lock(mutex);
    if (load) value.reset();
  }
};

// "warning: WHAT" -> "WHAT"; nullopt for any other log line.
std::optional<std::string> warning_of(std::string_view line) {
  constexpr std::string_view kPrefix = "warning: ";
  if (line.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  return std::string(line.substr(kPrefix.size()));
}

// What a node, a graph input's reader or an output's writer is given: its log lines go to the run log
// under `label`, and its warnings (each once) into `warnings`, guarded by `mutex`.
class RunContext final : public Context {
 public:
  RunContext(std::string label, ProgressSink* sink, const std::atomic<bool>* user_cancel, const std::atomic<bool>* stop,
             int threads, std::mutex& mutex, std::vector<std::string>& warnings)
      : label_(std::move(label)), sink_(sink), user_cancel_(user_cancel), stop_(stop), threads_(threads), mutex_(mutex),
        warnings_(warnings) {}
  void progress(double f) const override {
    if (sink_) sink_->progress(label_, f);
  }
  bool cancelled() const override { return (user_cancel_ && user_cancel_->load()) || stop_->load(); }
  void log(std::string_view m) const override {
    if (sink_) sink_->log(label_, std::string(m));
    if (auto w = warning_of(m)) {
      std::lock_guard lock(mutex_);
      if (std::find(warnings_.begin(), warnings_.end(), *w) == warnings_.end()) warnings_.push_back(std::move(*w));
    }
  }
  int threads() const override { return threads_; }

 private:
  std::string label_;
  ProgressSink* sink_;
  const std::atomic<bool>* user_cancel_;
  const std::atomic<bool>* stop_;
  int threads_;
  std::mutex& mutex_;
  std::vector<std::string>& warnings_;
};

class Executor {
 public:
  Executor(const Registry& reg, const Pipeline& pipe, const Cache& cache, const RunOptions& opt)
      : reg_(reg), pipe_(pipe), cache_(cache), opt_(opt), inputs_(pipe.inputs.size()), input_records_(pipe.inputs.size()),
        records_(pipe.nodes.size()) {
    for (std::size_t k = 0; k < pipe.inputs.size(); ++k)
      input_records_[k] = {pipe.inputs[k].name, pipe.inputs[k].path.string(), {}};
    outputs_.resize(pipe.nodes.size());
    for (std::size_t i = 0; i < pipe.nodes.size(); ++i) {
      const auto& inst = pipe.nodes[i];
      outputs_[i] = std::vector<std::unique_ptr<Slot>>(inst.type->outputs.size());
      for (auto& s : outputs_[i]) s = std::make_unique<Slot>();
      auto& r = records_[i];
      r.id = inst.id;
      r.type = inst.type->id;
      r.version = inst.type->version;
      r.variants = inst.variants;
      for (std::size_t p = 0; p < inst.inputs.size(); ++p) {
        const auto& src = inst.inputs[p];
        if (src.kind == Source::Kind::GraphInput) r.sources.push_back({inst.type->inputs[p].name, pipe.inputs[src.index].name});
        else if (src.kind == Source::Kind::NodeOutput)
          r.sources.push_back({inst.type->inputs[p].name, pipe.nodes[src.index].id + "." +
                                                              pipe.nodes[src.index].type->outputs[src.port].name});
      }
      for (const auto& o : inst.type->outputs) {
        r.output_names.push_back(o.name);
        r.output_types.push_back(o.type);
      }
    }
    for (auto& s : inputs_) s = std::make_unique<Slot>();
    for (const auto& inst : pipe.nodes) {
      for (const auto& s : inst.inputs)
        if (s.kind != Source::Kind::None) ++slot_of(s).consumers;
      for (const auto& p : inst.params)
        if (p.bound) ++slot_of(p.from).consumers;
    }
    for (const auto& o : pipe.outputs) ++slot_of(o.from).consumers;
    successors_.resize(pipe.nodes.size());
    pending_ = std::vector<std::atomic<int>>(pipe.nodes.size());
    for (std::size_t i = 0; i < pipe.nodes.size(); ++i) {
      std::set<int> preds = predecessors(static_cast<int>(i));
      pending_[i] = static_cast<int>(preds.size());
      for (int p : preds) successors_[p].push_back(static_cast<int>(i));
    }
  }

  std::set<int> predecessors(int i) const {
    std::set<int> preds;
    const auto& inst = pipe_.nodes[i];
    for (const auto& s : inst.inputs)
      if (s.kind == Source::Kind::NodeOutput) preds.insert(s.index);
    for (const auto& p : inst.params)
      if (p.bound) preds.insert(p.from.index);
    return preds;
  }

  RunReport run() {
    const auto t0 = Clock::now();
    t0_ = t0;
    int threads = opt_.threads > 0 ? opt_.threads : tbb::info::default_concurrency();
    tbb::global_control budget(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    threads_ = threads;
    for (std::size_t k = 0; k < pipe_.inputs.size(); ++k)
      inputs_[k]->load = [this, k]() {
        const auto& in = pipe_.inputs[k];
        try {
          return reg_.reader_for(in.type, in.path)->read(in.path, in.options, input_context(k));
        } catch (const std::exception& e) {
          if (auto a = allocation_error(e, input_subject(k), AllocationSite::File)) throw *a;
          throw;
        }
      };
    // Input digests first (usually memo hits); a failure here stops the run with a clear message.
    std::string input_error, input_help;
    tbb::task_group inputs_group;
    std::mutex err_mutex;
    for (std::size_t k = 0; k < pipe_.inputs.size(); ++k)
      inputs_group.run([&, k] {
        try {
          ValuePtr v;
          inputs_[k]->digest = input_digest(reg_, cache_, pipe_.inputs[k], &v, input_context(k));
          if (v) inputs_[k]->value = std::move(v);
        } catch (const std::exception& e) {
          auto a = allocation_error(e, input_subject(k), AllocationSite::File);
          std::lock_guard lock(err_mutex);
          input_error += std::string(input_error.empty() ? "" : "\n") + (a ? a->what() : e.what());
          if (a && input_help.empty()) input_help = a->help();
        }
      });
    inputs_group.wait();
    RunReport report;
    report.graph_file = pipe_.graph_file.string();
    report.variants = pipe_.variants;
    report.better = pipe_.better;
    if (!input_error.empty()) {
      for (auto& r : records_) {
        r.status = NodeStatus::Skipped;
        r.note = "graph input could not be read";
      }
      report.nodes = records_;
      NodeRecord failure;
      failure.id = "(inputs)";
      failure.type = "input";
      failure.status = NodeStatus::Failed;
      failure.error = input_error;
      failure.help = input_help;
      report.nodes.insert(report.nodes.begin(), failure);
      report.inputs = input_records_;
      report.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      return report;
    }
    // Roots are found before any starts: a running root lowers its successors' counts to 0 and starts
    // them itself, so scanning the counts while roots run would start those nodes a second time.
    std::vector<int> roots;
    for (std::size_t i = 0; i < pipe_.nodes.size(); ++i)
      if (pending_[i] == 0) roots.push_back(static_cast<int>(i));
    previous_outputs_ = load_output_stamps(cache_, pipe_);
    output_records_.resize(pipe_.outputs.size());
    output_started_.assign(pipe_.outputs.size(), 0);
    for (int i : roots) group_.run([this, i] { process(i); });
    group_.wait();
    write_outputs(report);
    report.inputs = input_records_;
    report.nodes = records_;
    report.cancelled = opt_.cancel && opt_.cancel->load();
    report.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    report.peak_memory_bytes = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;
    const auto not_cached = std::count_if(records_.begin(), records_.end(), [](const NodeRecord& r) { return r.cache_write_failed; });
    if (not_cached > 0)
      report.warnings.push_back(std::to_string(not_cached) + " of " + std::to_string(records_.size()) +
                                " node results were not stored in the cache " + cache_.root().string() + " (" +
                                first_cache_error_ + "); the next run computes them again\n"
                                "help: free space in the cache folder or make it writable, or pass --cache DIR");
    if (auto problem = save_run_record(cache_, pipe_, report))
      report.warnings.push_back("the run record was not saved in the cache (" + *problem +
                                "), so `plan` cannot compare the next run with this one");
    return report;
  }

 private:
  Slot& slot_of(const Source& s) {
    return s.kind == Source::Kind::GraphInput ? *inputs_[s.index] : *outputs_[s.index][s.port];
  }

  bool stopped() const { return stop_.load() || (opt_.cancel && opt_.cancel->load()); }

  RunContext context(std::string label, std::vector<std::string>& warnings) {
    return RunContext(std::move(label), opt_.progress, opt_.cancel, &stop_, threads_, notes_mutex_, warnings);
  }
  RunContext input_context(std::size_t k) { return context("input " + pipe_.inputs[k].name, input_records_[k].warnings); }
  std::string input_subject(std::size_t k) const {
    return "cannot read input '" + pipe_.inputs[k].name + "' (" + pipe_.inputs[k].path.string() + ")";
  }

  NodeStatus status_of(int i) {
    std::lock_guard lock(notes_mutex_);
    return records_[i].status;
  }

  void finish(int i) {
    if (opt_.progress) opt_.progress->finished(records_[i]);
    // The graph outputs this node feeds are written now, while later nodes run, not after the last one.
    if (status_of(i) == NodeStatus::Ran || status_of(i) == NodeStatus::Cached)
      for (std::size_t k = 0; k < pipe_.outputs.size(); ++k) {
        const auto& from = pipe_.outputs[k].from;
        if (from.kind != Source::Kind::NodeOutput || from.index != i) continue;
        output_started_[k] = 1;
        group_.run([this, k] { write_output(k); });
      }
    const auto& inst = pipe_.nodes[i];
    for (const auto& s : inst.inputs)
      if (s.kind != Source::Kind::None) slot_of(s).release();
    for (const auto& p : inst.params)
      if (p.bound) slot_of(p.from).release();
    for (int s : successors_[i])
      if (--pending_[s] == 0) group_.run([this, s] { process(s); });
  }

  // Resolves bound params from upstream numbers; checks them against the spec.
  std::vector<ParamValue> resolve_params(int i) {
    const auto& inst = pipe_.nodes[i];
    std::vector<ParamValue> values;
    for (std::size_t p = 0; p < inst.params.size(); ++p) {
      const auto& slot = inst.params[p];
      const auto& spec = inst.type->params[p];
      if (!slot.bound) {
        values.push_back(slot.literal);
        continue;
      }
      ValuePtr v = get_value(slot.from);
      std::optional<double> number;
      std::string available;
      for (const auto& n : v->numbers()) {
        if (n.name == slot.key) number = n.value;
        available += (available.empty() ? "" : ", ") + n.name;
      }
      const auto& src = pipe_.nodes[slot.from.index];
      const std::string from = src.id + "." + src.type->outputs[slot.from.port].name;
      if (!number)
        throw Error("param '" + spec.name + "' is bound to '" + slot.key + "' of " + from + ", which has no such number",
                    available.empty() ? "that output exposes no numbers" : "it has: " + available);
      ParamValue value;
      if (spec.kind == ParamKind::Float) value = *number;
      else if (spec.kind == ParamKind::Bool) value = *number != 0;
      else {
        if (*number != std::round(*number))
          throw Error("param '" + spec.name + "' takes a whole number but " + from + " gives " + param_text(*number));
        value = static_cast<std::int64_t>(std::llround(*number));
      }
      if (auto bad = check_param(spec, value))
        throw Error("param '" + spec.name + "' = " + param_text(value) + " (from " + from + ") " + *bad, spec.doc);
      values.push_back(value);
    }
    validate_bound_params(pipe_, i, values);
    return values;
  }

  ValuePtr get_value(const Source& s) {
    Slot& slot = slot_of(s);
    try {
      return slot.get();
    } catch (const CorruptEntry& e) {
      // A damaged entry upstream: recompute that node now (its own inputs load the same way), once, even
      // when several consumers find the damage at the same time. Recursive: the producer's own inputs
      // may need recovering too, on this thread.
      const int producer = s.index;
      {
        std::lock_guard lock(recover_mutex_);
        if (!recovered_.count(producer)) {
          {
            std::lock_guard notes(notes_mutex_);
            records_[producer].note = std::string(e.what()) + "; recomputed";
          }
          if (opt_.progress) opt_.progress->log(pipe_.nodes[producer].id, e.what());
          // It ran after all: the report must not call it cached.
          const auto t0 = Clock::now();
          try {
            compute(producer, resolve_params(producer));
          } catch (const std::exception& failure) {
            std::lock_guard notes(notes_mutex_);
            records_[producer].status = NodeStatus::Failed;
            records_[producer].error = failure.what();
            throw;
          }
          {
            std::lock_guard notes(notes_mutex_);
            records_[producer].status = NodeStatus::Ran;
            records_[producer].seconds += std::chrono::duration<double>(Clock::now() - t0).count();
          }
          recovered_.insert(producer);
        }
      }
      return slot.get();
    }
  }

  Digest key_of(int i, const std::vector<ParamValue>& params) {
    const auto& inst = pipe_.nodes[i];
    std::vector<Digest> digests;
    for (const auto& s : inst.inputs) digests.push_back(s.kind == Source::Kind::None ? Digest{} : slot_of(s).digest);
    return node_key(*inst.type, params, digests);
  }

  // Runs the node function and stores the result; sets the output slots to the fresh values.
  void compute(int i, const std::vector<ParamValue>& params) {
    const auto& inst = pipe_.nodes[i];
    std::vector<ValuePtr> in_values(inst.inputs.size());
    for (std::size_t p = 0; p < inst.inputs.size(); ++p)
      if (inst.inputs[p].kind != Source::Kind::None) in_values[p] = get_value(inst.inputs[p]);
    auto& r = records_[i];
    auto outs = inst.type->run(in_values, params, context(inst.id, r.warnings));
    std::vector<Digest> digests;
    std::vector<std::string> names;
    for (std::size_t p = 0; p < outs.size(); ++p) {
      if (outs[p]->type_name() != inst.type->outputs[p].type)
        throw Error("output '" + inst.type->outputs[p].name + "' is a " + std::string(outs[p]->type_name()) +
                    ", declared " + inst.type->outputs[p].type, "this is a bug in the node");
      digests.push_back(outs[p]->digest());
      names.push_back(inst.type->outputs[p].name);
    }
    const Digest key = key_of(i, params);
    std::optional<CacheEntry> stored;
    try {
      stored = cache_.store(key, inst.type->id, inst.type->version, names, outs, digests);
    } catch (const std::exception& e) {
      const std::string warning = std::string("result not cached: ") + e.what();
      if (opt_.progress) opt_.progress->log(inst.id, warning);
      std::lock_guard lock(notes_mutex_);
      r.warnings.push_back(warning);
      r.cache_write_failed = true;
      if (first_cache_error_.empty()) first_cache_error_ = e.what();
    }
    r.outputs = digests;
    r.summaries.clear();
    for (const auto& v : outs) r.summaries.push_back(v->summary());
    r.numbers.clear();
    for (std::size_t p = 0; p < outs.size(); ++p) {
      for (const auto& n : outs[p]->numbers()) r.numbers.push_back({names[p] + "." + n.name, n.value, n.unit});
      auto& slot = *outputs_[i][p];
      std::lock_guard lock(slot.mutex);
      slot.digest = digests[p];
      slot.value = outs[p];
      // Once stored, the value can be dropped from memory after its consumers and reloaded if needed.
      if (stored) slot.load = [this, e = *stored, p] { return cache_.load(reg_, e, p); };
      else slot.load = [v = outs[p]] { return v; };
      // An output nothing in this run reads (one a node returns for inspection only, say) leaves memory
      // now, not at the end of the run: the cache has it for whoever asks later.
      if (stored && slot.consumers.load() == 0) slot.value.reset();
    }
  }

  void process(int i) {
    auto& r = records_[i];
    const auto& inst = pipe_.nodes[i];
    const auto t0 = Clock::now();
    r.started = std::chrono::duration<double>(t0 - t0_).count();
    for (int p : predecessors(i)) {
      auto st = status_of(p);
      if (st == NodeStatus::Failed || st == NodeStatus::Skipped) {
        r.status = NodeStatus::Skipped;
        r.note = "upstream '" + records_[p].id + "' " + status_name(st);
        finish(i);
        return;
      }
    }
    if (stopped()) {
      r.status = NodeStatus::Skipped;
      r.note = opt_.cancel && opt_.cancel->load() ? "cancelled" : "not started: another node failed (use --keep-going)";
      finish(i);
      return;
    }
    try {
      auto params = resolve_params(i);
      for (std::size_t p = 0; p < params.size(); ++p) r.params.push_back({inst.type->params[p].name, param_text(params[p])});
      for (std::size_t p = 0; p < inst.inputs.size(); ++p)
        if (inst.inputs[p].kind != Source::Kind::None) r.inputs.push_back({inst.type->inputs[p].name, slot_of(inst.inputs[p]).digest});
      r.key = key_of(i, params);
      std::string problem;
      auto entry = cache_.lookup(r.key, &problem);
      if (!problem.empty()) r.note = problem;
      if (entry && entry->outputs.size() == inst.type->outputs.size()) {
        r.status = NodeStatus::Cached;
        for (std::size_t p = 0; p < entry->outputs.size(); ++p) {
          const auto& o = entry->outputs[p];
          for (const auto& n : o.numbers) r.numbers.push_back({o.name + "." + n.name, n.value, n.unit});
          r.outputs.push_back(o.digest);
          r.summaries.push_back(o.summary);
          auto& slot = *outputs_[i][p];
          slot.digest = o.digest;
          slot.load = [this, e = *entry, p] { return cache_.load(reg_, e, p); };
        }
      } else {
        if (opt_.progress) opt_.progress->started(inst.id, inst.type->id);
        compute(i, params);
        r.status = NodeStatus::Ran;
      }
    } catch (const Cancelled&) {
      r.status = NodeStatus::Skipped;
      r.note = "cancelled while running";
    } catch (const Error& e) {
      r.status = NodeStatus::Failed;
      r.error = e.what();
      r.help = e.help();
    } catch (const std::exception& e) {
      r.status = NodeStatus::Failed;
      const auto a = allocation_error(e, {}, AllocationSite::Node);
      r.error = a ? a->what() : e.what();
      if (a) r.help = a->help();
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (r.status == NodeStatus::Failed && !opt_.keep_going) stop_ = true;
    finish(i);
  }

  // One graph output: written unless the file already holds this digest (or it has no path).
  void write_output(std::size_t k) {
    const auto& o = pipe_.outputs[k];
    OutputRecord rec{o.name, o.variant, o.path.string(), "skipped", {}, {}, {}};
    // A graph input is always there by now (the run stops first when one cannot be read): an output
    // taken straight from it converts the file.
    const bool available = o.from.kind == Source::Kind::GraphInput ||
                           (o.from.kind == Source::Kind::NodeOutput && (status_of(o.from.index) == NodeStatus::Ran ||
                                                                        status_of(o.from.index) == NodeStatus::Cached));
    if (available) {
      rec.digest = slot_of(o.from).digest;
      if (o.path.empty() || output_is_current(previous_outputs_, o.path, rec.digest)) rec.status = "unchanged";
      else {
        try {
          ValuePtr v = get_value(o.from);
          reg_.writer_for(std::string(v->type_name()), o.path)->write(*v, o.path, context("output " + o.name, rec.warnings));
          rec.status = "written";
        } catch (const std::exception& e) {
          rec.status = "failed";
          const auto a = allocation_error(e, "cannot write '" + o.path.string() + "'", AllocationSite::File);
          rec.error = a ? a->what() : e.what();
        }
      }
    }
    slot_of(o.from).release();
    output_records_[k] = std::move(rec);
  }

  // The outputs no finished node has written (from graph inputs, or from nodes that failed), then all
  // records in the graph's order.
  void write_outputs(RunReport& report) {
    for (std::size_t k = 0; k < pipe_.outputs.size(); ++k)
      if (!output_started_[k]) write_output(k);
    report.outputs = std::move(output_records_);
  }

  const Registry& reg_;
  const Pipeline& pipe_;
  const Cache& cache_;
  const RunOptions& opt_;
  std::vector<std::unique_ptr<Slot>> inputs_;
  std::vector<InputRecord> input_records_;
  std::vector<std::vector<std::unique_ptr<Slot>>> outputs_;
  OutputStamps previous_outputs_;           // digests the output files held after the last run
  std::vector<OutputRecord> output_records_;  // by graph output
  std::vector<char> output_started_;        // by graph output: its writer was started when its node finished
  std::vector<NodeRecord> records_;
  std::vector<std::vector<int>> successors_;
  std::vector<std::atomic<int>> pending_;
  std::atomic<bool> stop_{false};
  std::mutex notes_mutex_;  ///< guards what other threads change in records (status, note, warnings)
  std::string first_cache_error_;  ///< why the first result could not be stored (guarded by notes_mutex_)
  std::recursive_mutex recover_mutex_;
  std::set<int> recovered_;  ///< instances recomputed after a corrupt entry (guarded by recover_mutex_)
  tbb::task_group group_;
  int threads_ = 1;
  Clock::time_point t0_;
};

}  // namespace

Digest node_key(const NodeType& type, const std::vector<ParamValue>& params, const std::vector<Digest>& inputs) {
  Hasher h;
  h.str("morphflow-cache-v1").str(type.id).i64(type.version);
  for (std::size_t p = 0; p < params.size(); ++p) {
    h.str(type.params[p].name).u64(params[p].index());
    std::visit([&h](const auto& v) {
      using T = std::decay_t<decltype(v)>;
      if constexpr (std::is_same_v<T, bool>) h.u64(v ? 1 : 0);
      else if constexpr (std::is_same_v<T, std::int64_t>) h.i64(v);
      else if constexpr (std::is_same_v<T, double>) h.f64(v);
      else if constexpr (std::is_same_v<T, std::string>) h.str(v);
      else if constexpr (std::is_same_v<T, std::vector<double>>) {
        h.u64(v.size());
        for (double x : v) h.f64(x);
      } else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) {
        h.u64(v.size());
        for (auto x : v) h.i64(x);
      } else {
        h.u64(v.size());
        for (const auto& x : v) h.str(x);
      }
    }, params[p]);
  }
  for (const auto& d : inputs) {
    if (d.empty()) h.str("absent");
    else h.digest(d);
  }
  return h.finish();
}

RunReport run_pipeline(const Registry& registry, const Pipeline& pipeline, const Cache& cache, const RunOptions& options) {
  Executor ex(registry, pipeline, cache, options);
  return ex.run();
}

}  // namespace mf
