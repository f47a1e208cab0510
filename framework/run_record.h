// The record of a graph's last run in a cache (for `plan` and for skipping unchanged output files).
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/run.h"

namespace mf {

/// File stamps of outputs written by the last run: path -> "digest size mtime_ns".
using OutputStamps = std::map<std::string, std::string>;

/// Records the run for `plan`; returns why it could not (e.g. a read-only cache), which costs only that.
std::optional<std::string> save_run_record(const Cache& cache, const Pipeline& pipeline, const RunReport& report);
OutputStamps load_output_stamps(const Cache& cache, const Pipeline& pipeline);
/// True when `path` is the very file the last run wrote with this digest (same size and mtime).
bool output_is_current(const OutputStamps& stamps, const std::filesystem::path& path, const Digest& digest);

}  // namespace mf
