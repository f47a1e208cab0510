#include "framework/progress.h"

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace mf {

namespace {

using Clock = std::chrono::steady_clock;

class TerminalProgress final : public ProgressSink {
 public:
  TerminalProgress(std::FILE* out, bool tty) : out_(out), tty_(tty) {
    if (tty_) painter_ = std::thread([this] { paint_loop(); });
  }
  ~TerminalProgress() override {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    if (painter_.joinable()) painter_.join();
  }

  void started(const std::string& id, const std::string& type) override {
    std::lock_guard lock(mutex_);
    running_[id] = {type, -1.0, Clock::now()};
    if (!tty_) std::fprintf(out_, "start   %s (%s)\n", id.c_str(), type.c_str());
  }
  void progress(const std::string& id, double fraction) override {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(id); it != running_.end()) it->second.fraction = fraction;
  }
  void log(const std::string& id, const std::string& message) override {
    std::lock_guard lock(mutex_);
    print_above("[" + id + "] " + message);
  }
  void finished(const NodeRecord& r) override {
    std::lock_guard lock(mutex_);
    running_.erase(r.id);
    if (r.status == NodeStatus::Cached && tty_) return;  // a wall of "cached" lines helps nobody on a terminal
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-8s", status_name(r.status));
    std::string line = std::string(buf) + r.id + " (" + r.type + ")";
    if (r.status == NodeStatus::Ran || r.status == NodeStatus::Failed) {
      std::snprintf(buf, sizeof buf, " %.2f s", r.seconds);
      line += buf;
    }
    if (!r.error.empty()) line += ": " + r.error;
    else if (!r.note.empty()) line += ": " + r.note;
    print_above(line);
  }

 private:
  struct Running {
    std::string type;
    double fraction;
    Clock::time_point start;
  };

  // Called with the mutex held.
  void print_above(const std::string& line) {
    if (tty_) erase_board();
    std::fprintf(out_, "%s\n", line.c_str());
    if (tty_) draw_board();
    std::fflush(out_);
  }
  void erase_board() {
    for (int i = 0; i < board_lines_; ++i) std::fprintf(out_, "\033[1A\033[2K");
    board_lines_ = 0;
  }
  void draw_board() {
    auto now = Clock::now();
    for (const auto& [id, r] : running_) {
      double secs = std::chrono::duration<double>(now - r.start).count();
      if (r.fraction >= 0) std::fprintf(out_, "  [%3.0f%%] %s (%s) %.1f s\n", 100 * r.fraction, id.c_str(), r.type.c_str(), secs);
      else std::fprintf(out_, "  [ .. ] %s (%s) %.1f s\n", id.c_str(), r.type.c_str(), secs);
      ++board_lines_;
    }
  }
  void paint_loop() {
    std::unique_lock lock(mutex_);
    while (!done_) {
      wake_.wait_for(lock, std::chrono::milliseconds(200));
      erase_board();
      if (!done_) draw_board();
      std::fflush(out_);
    }
  }

  std::FILE* out_;
  bool tty_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, Running> running_;
  int board_lines_ = 0;
  bool done_ = false;
  std::thread painter_;
};

}  // namespace

std::unique_ptr<ProgressSink> make_terminal_progress(std::FILE* out, bool tty) {
  return std::make_unique<TerminalProgress>(out, tty);
}

}  // namespace mf
