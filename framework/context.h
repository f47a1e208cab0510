// What a running node may use: progress, cancellation, a logger and its thread budget.
#pragma once
#include <cstdint>
#include <functional>
#include <string_view>

#include "framework/error.h"

namespace mf {

/// Given to every node run. Nodes never see the scheduler, cache, YAML or terminal.
class Context {
 public:
  virtual ~Context() = default;
  /// Reports completion in [0, 1]; cheap, may be called often.
  virtual void progress(double fraction) const { (void)fraction; }
  virtual bool cancelled() const { return false; }
  /// Throws Cancelled when the run was cancelled; call it between iterations.
  void check_cancelled() const {
    if (cancelled()) throw Cancelled();
  }
  /// A line for the run log (not the terminal's progress display).
  virtual void log(std::string_view message) const { (void)message; }
  /// How many threads this node may use (the global budget).
  virtual int threads() const { return 1; }
};

/// A context that reports nothing and is never cancelled: for tests and direct calls.
inline const Context& null_context() {
  static const Context ctx;
  return ctx;
}

/// The threading seam for nodes (with parallel_invoke): calls body(lo, hi) on disjoint chunks of [begin, end) in parallel
/// (TBB, under the global thread budget). `grain` is the smallest chunk worth a task.
void parallel_for(std::int64_t begin, std::int64_t end, std::int64_t grain,
                  const std::function<void(std::int64_t, std::int64_t)>& body);

/// Runs `a` and `b` at once when a second thread is free (each on one thread: their own bits do not
/// depend on the thread count); returns when both have.
void parallel_invoke(const std::function<void()>& a, const std::function<void()>& b);

}  // namespace mf
