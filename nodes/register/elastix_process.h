// Running the elastix executable from a node: finding it, a private temporary folder, and a child process
// that a cancelled run stops.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "framework/context.h"

namespace mf::nodes::registration {

/// The `name` executable (e.g. "elastix") in a folder of PATH, else /usr/bin. Throws mf::Error naming the
/// Debian package `elastix` when it is not installed.
std::filesystem::path find_elastix_executable(const std::string& name = "elastix");

/// A fresh folder under the system temporary folder, removed with its contents when destroyed.
class TempFolder {
 public:
  explicit TempFolder(const std::string& prefix);
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Runs `exe` with `args` in the folder `cwd`, its standard output and error going to `log`, and returns its
/// exit status (-1 when it died of a signal). Polls `ctx`: a cancelled run kills the child and throws
/// Cancelled. Throws mf::Error when the process cannot be started.
int run_process(const std::filesystem::path& exe, const std::vector<std::string>& args, const std::filesystem::path& cwd,
                const std::filesystem::path& log, const Context& ctx);

}  // namespace mf::nodes::registration
