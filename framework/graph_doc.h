// The parsed form of one YAML graph file, before expansion (internal to the loader).
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "framework/graph.h"

namespace mf::detail {

/// A param as written: a scalar or list literal (as text), or a binding {from: node.port, key: name}.
struct RawParam {
  std::string name;
  SourceLoc loc;
  bool bound = false;
  std::string from, key;
  std::string text;
  SourceLoc name_loc;  ///< of the param's name (errors about the name point here, about the value at `loc`)
};

struct InputDecl {
  std::string name, type, doc, default_path;
  /// `optional: true`: with no file (no default, no --input) the input is absent, and the optional ports
  /// it feeds are left unconnected (a node's optional mask, say); a required port fed by it is an error.
  bool optional = false;
  ReadOptions options;
  SourceLoc loc, path_loc;
};

struct PortBinding {
  std::string port, source;
  SourceLoc loc;       ///< of the source
  SourceLoc port_loc;  ///< of the port name
};

struct NodeDecl {
  std::string id;
  std::string type;        ///< node type id, or empty for a subgraph node
  std::string graph_file;  ///< subgraph file (relative to this file), or empty
  std::vector<PortBinding> in;
  std::vector<RawParam> params;
  SourceLoc loc, type_loc;
};

struct OutputDecl {
  std::string name, from, path;
  SourceLoc loc, from_loc, path_loc;
};

/// One node's change in a variant: a new type (params replaced) and/or param overrides.
struct NodeChange {
  std::string node;
  std::string type;
  std::vector<RawParam> params;
  SourceLoc loc;
};

struct VariantDecl {
  std::string name;
  std::vector<NodeChange> changes;
  SourceLoc loc;
};

struct GraphDoc {
  std::filesystem::path file;  ///< absolute
  std::string doc;
  std::vector<InputDecl> inputs;
  std::vector<NodeDecl> nodes;
  std::vector<OutputDecl> outputs;
  std::vector<VariantDecl> variants;
  std::map<std::string, std::string> better;  ///< scalar name -> "higher" | "lower" (for comparison tables)
  bool unreadable = false;  ///< missing or not YAML: already reported, nothing else to check
  const NodeDecl* find_node(const std::string& id) const;
};

/// Parses a graph file; problems go to `diags` (the result is partial then).
GraphDoc parse_graph_file(const std::filesystem::path& file, std::vector<Diagnostic>& diags);

}  // namespace mf::detail
