#include "nodes/register/elastix_process.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "framework/error.h"

namespace mf::nodes::registration {

namespace fs = std::filesystem;

fs::path find_elastix_executable(const std::string& name) {
  const char* env = std::getenv("PATH");
  std::string dirs = env ? env : "";
  dirs += ":/usr/bin";
  for (std::size_t at = 0; at <= dirs.size();) {
    const auto end = std::min(dirs.find(':', at), dirs.size());
    const fs::path dir = dirs.substr(at, end - at);
    at = end + 1;
    if (dir.empty()) continue;
    const fs::path exe = dir / name;
    std::error_code ec;
    if (fs::is_regular_file(exe, ec) && ::access(exe.c_str(), X_OK) == 0) return exe;
  }
  throw Error("the " + name + " executable is not installed (register.elastix runs it)",
              "install the Debian package elastix (apt-get install elastix), or register with register.affine and "
              "register.ffd_level");
}

TempFolder::TempFolder(const std::string& prefix) {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  std::string pattern = (base / (prefix + "XXXXXX")).string();
  if (!::mkdtemp(pattern.data()))
    throw Error("cannot create a temporary folder under '" + base.string() + "': " + std::strerror(errno),
                "check that the temporary folder (TMPDIR) exists and is writable");
  path_ = pattern;
}

TempFolder::~TempFolder() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

int run_process(const fs::path& exe, const std::vector<std::string>& args, const fs::path& cwd, const fs::path& log,
                const Context& ctx) {
  std::vector<std::string> storage{exe.string()};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) throw Error("cannot create '" + log.string() + "': " + std::strerror(errno), "check the temporary folder");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(out);
    throw Error(std::string("cannot start ") + exe.string() + ": " + std::strerror(errno), "check the system's process limits");
  }
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out);
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw Error(std::string("lost the ") + exe.string() + " process: " + std::strerror(errno));
    if (ctx.cancelled()) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      throw Cancelled();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace mf::nodes::registration
