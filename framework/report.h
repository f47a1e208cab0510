// What a run tells people: the JSON report, the end-of-run table, Graphviz DOT, ablation comparisons.
#pragma once
#include <filesystem>
#include <map>
#include <string>

#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"

namespace mf {

/// One entry per node (id, type, status, seconds, key, scalars, variants, error), totals, peak memory.
std::string report_json(const RunReport& report);
/// Reads a report written by report_json back (what `morphflow report` renders).
RunReport read_report(const std::filesystem::path& path);
/// Reads a report written by report_json: node id -> status, and "id@variant" -> status for each variant
/// an instance belongs to (for `dot --report`).
std::map<std::string, std::string> read_report_statuses(const std::filesystem::path& path);
/// A fixed-width table of the same, for the terminal.
std::string report_table(const RunReport& report);
/// Graphviz DOT of a pipeline, nodes coloured by status when `statuses` has them ("id@variant", else "id").
std::string pipeline_dot(const Pipeline& pipeline, const std::map<std::string, std::string>& statuses = {});
/// The scalars of each variant of a run, split into those that differ between variants and those that
/// are the same in all (the shared prefix's), with the best variant(s) of each differing column where the
/// graph's 'better:' says which way it improves.
struct Comparison {
  std::vector<std::string> variants;
  std::vector<std::string> columns;   ///< every "node.port.number" seen, in report order
  std::vector<std::string> varying;   ///< columns whose value differs (or is missing) in some variant
  std::vector<std::string> constant;  ///< columns equal in every variant
  std::map<std::string, std::map<std::string, double>> values;  ///< variant -> column -> value
  std::map<std::string, std::string> better;                     ///< varying column -> higher | lower
  std::map<std::string, std::vector<std::string>> best;          ///< varying column -> best variants
  const double* value(const std::string& variant, const std::string& column) const;
};
Comparison compare_variants(const RunReport& report);
/// A number to `digits` significant digits ("%.4g"), integers below 1e9 in full.
std::string significant(double value, int digits = 4);
/// Rows = variants, columns = every "node.port.number" seen, full precision. Empty with one variant.
std::string comparison_csv(const RunReport& report);
/// For people: the constant scalars once above, a table of the differing ones to 4 significant digits,
/// the best value per column in bold. Empty with one variant.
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
