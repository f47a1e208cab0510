// Errors that carry what went wrong and how to fix it; the framework adds where.
#pragma once
#include <stdexcept>
#include <string>

namespace mf {

/// A user-facing error: `what` is lowercase without a trailing period, `help` says how to fix it.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, std::string help = {})
      : std::runtime_error(what), help_(std::move(help)) {}
  const std::string& help() const { return help_; }

 private:
  std::string help_;
};

/// Thrown by Context::check_cancelled when the run was cancelled (Ctrl-C or a failing sibling).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace mf
