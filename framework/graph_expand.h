// Internal to the loader: expands parsed graph files into a Pipeline (subgraphs inlined, connections and
// params resolved and checked, identical instances across variants merged).
#pragma once
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "framework/graph.h"
#include "framework/graph_doc.h"

namespace mf::detail {

namespace fs = std::filesystem;

std::vector<std::string> names_of(const std::vector<PortSpec>& ports);
/// "did you mean 'x'?" for the nearest candidate, else `fallback`.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates, const std::string& fallback);
/// "a.b.c" -> {"a.b", "c"}; no dot -> {text, ""}.
std::pair<std::string, std::string> split_last_dot(const std::string& text);
/// "a.b.c" -> {"a", "b.c"} (node ids have no dots, so "sub.inner.param" names "inner.param" of "sub").
std::pair<std::string, std::string> split_first_dot(const std::string& text);

class Expander {
 public:
  Expander(const Registry& reg, Pipeline& pipe, std::vector<Diagnostic>& diags) : reg_(reg), pipe_(pipe), diags_(diags) {}

  // One graph file being expanded under an id prefix ("" at top level, "reg/" inside node "reg").
  struct Scope {
    const GraphDoc* doc = nullptr;
    std::string prefix;
    std::map<std::string, Source> inputs;                       // graph input name -> source
    std::set<std::string> absent;  // optional graph inputs without a file here: they connect nothing
    std::map<std::string, std::vector<RawParam>> param_overrides;  // node id -> params set by the parent
    std::map<std::string, int> state;                           // 1 = expanding, 2 = done
    std::map<std::string, std::map<std::string, Source>> outputs;  // node id -> port -> source
    std::map<std::string, std::map<std::string, std::string>> failed;  // invalid node -> port -> type
    std::vector<std::string> stack;
    std::vector<fs::path> files;  // subgraph nesting, to refuse recursive graphs
  };

  void error(const SourceLoc& loc, std::string message, std::string help = {});

  const GraphDoc& doc_for(const fs::path& file);

  int input_slot(const std::string& name, const std::string& type, const fs::path& path, const ReadOptions& options,
                 const SourceLoc& path_loc);

  // Resolves "input" or "node.port" in a scope. Returns a None source on error (already reported).
  // `type` is set even when the source node itself is invalid, so its consumers can still be checked.
  Source resolve(Scope& scope, const std::string& text, const SourceLoc& loc, std::string* type = nullptr);

  // Expands a node (and, first, everything it reads). Returns false if it could not be built.
  bool expand_node(Scope& scope, const NodeDecl& decl);

  bool expand_subgraph(Scope& scope, const NodeDecl& decl);

  // Adds an instance, or returns the identical one already there (same type, params and sources).
  int add_instance(Instance inst);

  void set_variant(const std::string& name) { variant_ = name; }
  std::map<fs::path, GraphDoc>& docs() { return docs_; }

 private:
  // expand_plain's phases: the type, the connections, the params, the cross-param check.
  bool expand_plain(Scope& scope, const NodeDecl& decl);
  const NodeType* find_type(const NodeDecl& decl);
  // A binding to an absent optional input: true when `source` names one (then it connects nothing), after
  // checking the input's declared type against the port's.
  bool absent_input(const Scope& scope, const PortBinding& b, const std::string& port_type, const std::string& who);
  bool connect_inputs(Scope& scope, const NodeDecl& decl, Instance& inst, const std::string& who);
  bool set_params(Scope& scope, const NodeDecl& decl, Instance& inst, const std::string& who);
  bool bind_param(Scope& scope, const RawParam& p, const ParamSpec& spec, ParamSlot& slot, const std::string& who);
  bool literal_param(const RawParam& p, const ParamSpec& spec, ParamSlot& slot, const std::string& who);
  bool check_params(const NodeDecl& decl, const Instance& inst, const std::string& who);

  const Registry& reg_;
  Pipeline& pipe_;
  std::vector<Diagnostic>& diags_;
  std::map<fs::path, GraphDoc> docs_;
  std::map<std::string, int> signatures_;
  std::string variant_;
};

}  // namespace mf::detail
