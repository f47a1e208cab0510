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
// The same faults come back whenever a freed volume's memory goes back to the kernel and the next volume
// gets fresh pages (the kernel zeroes each one: clear_page was 13% of perf's samples in one level), so
// malloc also keeps what it has: no mmap per allocation (mmap_max=0, every block from the heaps) and no
// trimming of the heap's top. Case A register_mono: 18.5 -> 16.6 s; peak RSS 1.14 -> 1.45 GB, as freed
// blocks are reused rather than returned. And one arena for every thread (arena_max=1): each thread's own
// arena kept the blocks it had freed for itself, so a volume a worker freed in one node was not reused by
// another thread in the next (case A register_multimodal_fine: peak RSS 2.09 -> 1.53 GB, 39.6 -> 37.3 s;
// the nodes' inner loops do not allocate, so one arena's lock costs nothing measurable).
void reexec_with_huge_pages(char** argv) {
  const char* old = std::getenv("GLIBC_TUNABLES");
  std::string tunables = old ? old : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables += (tunables.empty() ? "" : ":") +
              std::string("glibc.malloc.hugetlb=1:glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=4294967295:glibc.malloc.arena_max=1");
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not re-executed (no /proc, say): run as we are, without leaving the tunable to child processes.
  if (old) setenv("GLIBC_TUNABLES", old, 1);
  else unsetenv("GLIBC_TUNABLES");
}

}  // namespace mf::tools
