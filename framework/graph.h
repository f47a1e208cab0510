// A loaded, validated pipeline: graph inputs, node instances (subgraphs inlined, variants expanded and
// de-duplicated) and graph outputs, each with the YAML location it came from.
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "framework/param.h"
#include "framework/registry.h"

namespace mf {

struct SourceLoc {
  std::string file;
  int line = 0, column = 0;  ///< 1-based; 0 = unknown
  std::string str() const;   ///< "file:line:column"
};

/// One problem found while loading a graph: where, what, how to fix.
struct Diagnostic {
  SourceLoc loc;
  std::string message, help;
  std::string str() const;  ///< "error: file:l:c: message\nhelp: ..."
};

/// Thrown by load_pipeline with every problem found (not just the first).
class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// Where an instance's input comes from.
struct Source {
  enum class Kind { None, GraphInput, NodeOutput };
  Kind kind = Kind::None;
  int index = -1;  ///< graph input index or instance index
  int port = -1;   ///< output port of the instance
  bool operator==(const Source&) const = default;
};

/// A param value: a literal, or a number looked up by `key` in an upstream value's numbers().
struct ParamSlot {
  ParamValue literal;
  bool bound = false;
  Source from;
  std::string key;
};

struct Instance {
  std::string id;  ///< "ffd1", or "reg/ffd1" inside a subgraph node "reg"
  const NodeType* type = nullptr;
  std::vector<Source> inputs;     ///< by input port
  std::vector<ParamSlot> params;  ///< by param declaration order, defaults filled in
  std::vector<std::string> variants;  ///< the variants this instance belongs to
  SourceLoc loc;
};

struct InputSlot {
  std::string name, type;
  std::filesystem::path path;  ///< absolute
  ReadOptions options;
  SourceLoc path_loc;  ///< where the file was named: a graph's 'default:' or "--input NAME"
};

struct OutputSlot {
  std::string name;
  std::string variant;
  Source from;
  std::filesystem::path path;  ///< absolute; empty = not written to a file
  SourceLoc path_loc;          ///< where the path was named: the graph's 'path:' or "--output NAME"
};

struct Pipeline {
  std::filesystem::path graph_file;  ///< absolute
  std::vector<InputSlot> inputs;
  std::vector<Instance> nodes;  ///< topologically ordered
  std::vector<OutputSlot> outputs;
  std::vector<std::string> variants;  ///< {"base"} when the graph declares none
  std::map<std::string, std::string> better;  ///< scalar name -> "higher" | "lower", from the graph's 'better:'
  /// Type name a source produces.
  std::string source_type(const Source& s) const;
  /// Index of the instance with this id in a variant, or -1.
  int find(const std::string& id, const std::string& variant) const;
};

/// Command-line changes applied before validation.
struct Overrides {
  std::vector<std::pair<std::string, std::string>> set;     ///< "node.param" -> value text
  std::map<std::string, std::string> inputs;                ///< input name -> path (relative to cwd)
  std::map<std::string, std::string> outputs;               ///< output name -> path (relative to cwd)
  std::vector<std::pair<std::string, std::string>> sweeps;  ///< "node.param" -> "v1,v2,..."
};

/// Loads, expands and validates a graph file. Throws GraphError listing every problem.
Pipeline load_pipeline(const Registry& registry, const std::filesystem::path& graph_file,
                       const Overrides& overrides = {});

/// The files a run would write, one line each for `plan`: "write  NAME -> /absolute/path" (with
/// " (VARIANT)" after the name when the graph has several), so a path that climbs out of the graph's
/// folder is seen before anything is written there.
std::vector<std::string> plan_outputs(const Pipeline& pipeline);

/// The node's cross-param check once its bound params are known (the executor calls it before running
/// the node; at load time the check saw those params as unknown). Throws mf::Error naming the bound values.
void validate_bound_params(const Pipeline& pipeline, int instance, const std::vector<ParamValue>& values);

}  // namespace mf
