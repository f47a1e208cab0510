// What a run tells people: the JSON report, the end-of-run table, Graphviz DOT, ablation comparisons.
#pragma once
#include <filesystem>
#include <string>

#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"

namespace mf {

/// One entry per node (id, type, status, seconds, key, scalars, variants, error), totals, peak memory.
std::string report_json(const RunReport& report);
/// Reads a report written by report_json: node id -> status, and "id@variant" -> status for each variant
/// an instance belongs to (for `dot --report`).
std::map<std::string, std::string> read_report_statuses(const std::filesystem::path& path);
/// A fixed-width table of the same, for the terminal.
std::string report_table(const RunReport& report);
/// Graphviz DOT of a pipeline, nodes coloured by status when `statuses` has them ("id@variant", else "id").
std::string pipeline_dot(const Pipeline& pipeline, const std::map<std::string, std::string>& statuses = {});
/// Rows = variants, columns = every "node.port.number" seen; CSV and Markdown. Empty with one variant.
std::string comparison_csv(const RunReport& report);
std::string comparison_markdown(const RunReport& report);

/// The first sentence of a node doc: up to the first period outside parentheses that ends the text or
/// is followed by a space and an upper-case letter ("(Catte et al. 1992)" and "eq. 3.5" do not end it).
std::string first_sentence(const std::string& doc);
/// `morphflow nodes`: one line per node type and the first sentence of its doc.
std::string describe_registry(const Registry& registry);
/// `morphflow nodes TYPE`: ports and params with defaults, units, ranges and docs.
std::string describe_node(const NodeType& type);
/// `morphflow nodes --json`: the whole registry, for editors.
std::string registry_json(const Registry& registry);

/// Writes text to a file atomically (for reports and tables).
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace mf
