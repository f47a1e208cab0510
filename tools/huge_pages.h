// Transparent huge pages for the CLI's volumes (see huge_pages.cpp for why this needs a re-exec).
#pragma once

namespace mf::tools {

/// Re-executes this process once with glibc's malloc told to advise huge pages for its large blocks
/// (GLIBC_TUNABLES=glibc.malloc.hugetlb=1), to keep its freed blocks and to share one arena between
/// threads; returns (and the process goes on as it is) when the tunable
/// is already set or the re-exec fails.
void reexec_with_huge_pages(char** argv);

}  // namespace mf::tools
