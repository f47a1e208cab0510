#include "tools/huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace mf::tools {

// Every volume of a few MB and up is a fresh mmap: Debian's transparent huge pages are "madvise" only, so
// each 4 KB page of it faults separately when first written, and on a virtual machine the faults cost more
// than the loops that fill the volume (perf on realreg case A, 339x339x241: copying an 88 MB working field
// 0.26 s, 0.06 s with huge pages; one B-spline level 19 s -> 14 s). glibc's malloc advises huge pages for
// its mmaps when the tunable glibc.malloc.hugetlb is 1, but tunables are read only at start-up: hence the
// re-exec, before anything else has run.
void reexec_with_huge_pages(char** argv) {
  const char* old = std::getenv("GLIBC_TUNABLES");
  std::string tunables = old ? old : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables += (tunables.empty() ? "" : ":") + std::string("glibc.malloc.hugetlb=1");
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not re-executed (no /proc, say): run as we are, without leaving the tunable to child processes.
  if (old) setenv("GLIBC_TUNABLES", old, 1);
  else unsetenv("GLIBC_TUNABLES");
}

}  // namespace mf::tools
