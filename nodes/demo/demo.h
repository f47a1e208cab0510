// The built-in demo: writes graphs/demo.yaml and graphs/synthetic_level1.yaml (compiled in) into a folder,
// and summarises a run of it: where the files are, the node error against the truth, the JR tables.
#pragma once
#include <filesystem>
#include <string>

namespace mf {
class Cache;
class Registry;
struct RunReport;

/// Writes DIR/demo.yaml and DIR/synthetic_level1.yaml (the routine it runs as a subgraph); the demo's
/// data are made by its own nodes (no download, no input files). Returns the demo graph's path.
std::filesystem::path prepare_demo(const std::filesystem::path& dir);

/// What a user wants to see after `morphflow demo DIR`: the ParaView-ready files written, the node and
/// surface errors, and the Jacobian ratio tables of the atlas and of the patient mesh before and after
/// repair (loaded from the cache, where the run left them).
std::string demo_summary(const Registry& registry, const Cache& cache, const RunReport& report,
                         const std::filesystem::path& dir);
}  // namespace mf
