// GraphDoc -> Pipeline: applies overrides and variants, inlines subgraphs, resolves and type-checks every
// connection and param, and merges identical instances across variants so shared prefixes run once.
#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "framework/graph.h"
#include "framework/graph_doc.h"

namespace mf {

std::string SourceLoc::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string Diagnostic::str() const {
  std::string s = "error: " + (loc.file.empty() ? std::string() : loc.str() + ": ") + message;
  if (!help.empty()) s += "\nhelp: " + help;
  return s;
}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& diags) {
  std::string s;
  for (const auto& d : diags) s += (s.empty() ? "" : "\n") + d.str();
  return s;
}
}  // namespace

GraphError::GraphError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::string Pipeline::source_type(const Source& s) const {
  if (s.kind == Source::Kind::GraphInput) return inputs[s.index].type;
  if (s.kind == Source::Kind::NodeOutput) return nodes[s.index].type->outputs[s.port].type;
  return {};
}

int Pipeline::find(const std::string& id, const std::string& variant) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].id == id && std::count(nodes[i].variants.begin(), nodes[i].variants.end(), variant))
      return static_cast<int>(i);
  return -1;
}

namespace {

using namespace detail;
namespace fs = std::filesystem;

std::vector<std::string> names_of(const std::vector<PortSpec>& ports) {
  std::vector<std::string> out;
  for (const auto& p : ports) out.push_back(p.name);
  return out;
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates, const std::string& fallback) {
  auto near = Registry::nearest(name, candidates);
  if (!near.empty()) return "did you mean '" + near + "'?";
  return fallback;
}

// Splits "a.b.c" at the last dot: {"a.b", "c"}; no dot -> {text, ""}.
std::pair<std::string, std::string> split_last_dot(const std::string& text) {
  auto dot = text.rfind('.');
  if (dot == std::string::npos) return {text, ""};
  return {text.substr(0, dot), text.substr(dot + 1)};
}

// Splits a --set/--sweep target "node.param" at the first dot (node ids have none), so that
// "sub.inner.param" names param "inner.param" of subgraph node "sub".
std::pair<std::string, std::string> split_first_dot(const std::string& text) {
  auto dot = text.find('.');
  if (dot == std::string::npos) return {text, ""};
  return {text.substr(0, dot), text.substr(dot + 1)};
}

class Expander {
 public:
  Expander(const Registry& reg, Pipeline& pipe, std::vector<Diagnostic>& diags) : reg_(reg), pipe_(pipe), diags_(diags) {}

  // One graph file being expanded under an id prefix ("" at top level, "reg/" inside node "reg").
  struct Scope {
    const GraphDoc* doc = nullptr;
    std::string prefix;
    std::map<std::string, Source> inputs;                       // graph input name -> source
    std::map<std::string, std::vector<RawParam>> param_overrides;  // node id -> params set by the parent
    std::map<std::string, int> state;                           // 1 = expanding, 2 = done
    std::map<std::string, std::map<std::string, Source>> outputs;  // node id -> port -> source
    std::map<std::string, std::map<std::string, std::string>> failed;  // invalid node -> port -> type
    std::vector<std::string> stack;
    std::vector<fs::path> files;  // subgraph nesting, to refuse recursive graphs
  };

  void error(const SourceLoc& loc, std::string message, std::string help = {}) {
    diags_.push_back({loc, std::move(message), std::move(help)});
  }

  const GraphDoc& doc_for(const fs::path& file) {
    auto it = docs_.find(file);
    if (it == docs_.end()) it = docs_.emplace(file, parse_graph_file(file, diags_)).first;
    return it->second;
  }

  int input_slot(const std::string& name, const std::string& type, const fs::path& path, const ReadOptions& options) {
    for (std::size_t i = 0; i < pipe_.inputs.size(); ++i) {
      const auto& s = pipe_.inputs[i];
      if (s.path == path && s.type == type && s.options == options) return static_cast<int>(i);
    }
    pipe_.inputs.push_back({name, type, path, options});
    return static_cast<int>(pipe_.inputs.size() - 1);
  }

  // Resolves "input" or "node.port" in a scope. Returns a None source on error (already reported).
  // `type` is set even when the source node itself is invalid, so its consumers can still be checked.
  Source resolve(Scope& scope, const std::string& text, const SourceLoc& loc, std::string* type = nullptr) {
    auto [node, port] = split_last_dot(text);
    if (port.empty()) {
      auto it = scope.inputs.find(text);
      if (it != scope.inputs.end()) {
        if (type && it->second.kind != Source::Kind::None) *type = pipe_.source_type(it->second);
        return it->second;
      }
      std::vector<std::string> names;
      for (const auto& [n, s] : scope.inputs) names.push_back(n);
      for (const auto& n : scope.doc->nodes) names.push_back(n.id);
      if (scope.doc->find_node(text))
        error(loc, "'" + text + "' is a node, not a graph input", "name one of its outputs: '" + text + ".PORT'");
      else
        error(loc, "unknown graph input '" + text + "'",
              did_you_mean(text, names, "declare it under 'inputs', or write node.port for a node's output"));
      return {};
    }
    const NodeDecl* decl = scope.doc->find_node(node);
    if (!decl) {
      std::vector<std::string> ids;
      for (const auto& n : scope.doc->nodes) ids.push_back(n.id);
      error(loc, "unknown node '" + node + "' in source '" + text + "'", did_you_mean(node, ids, "check the node ids under 'nodes'"));
      return {};
    }
    if (!expand_node(scope, *decl)) {
      if (type)
        if (auto f = scope.failed.find(node); f != scope.failed.end())
          if (auto p = f->second.find(port); p != f->second.end()) *type = p->second;
      return {};
    }
    const auto& ports = scope.outputs[node];
    auto it = ports.find(port);
    if (it != ports.end()) {
      if (type) *type = pipe_.source_type(it->second);
      return it->second;
    }
    std::vector<std::string> names;
    for (const auto& [n, s] : ports) names.push_back(n);
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    error(loc, "node '" + node + "' has no output '" + port + "'", did_you_mean(port, names, "its outputs are: " + all));
    return {};
  }

  // Expands a node (and, first, everything it reads). Returns false if it could not be built.
  bool expand_node(Scope& scope, const NodeDecl& decl) {
    int& st = scope.state[decl.id];
    if (st == 2) return scope.outputs.count(decl.id) > 0;
    if (st == 1) {
      auto from = std::find(scope.stack.begin(), scope.stack.end(), decl.id);
      std::string cycle;
      for (auto it = from; it != scope.stack.end(); ++it) cycle += *it + " -> ";
      cycle += decl.id;
      error(decl.loc, "cycle: " + cycle, "a node cannot depend on its own output; break the loop");
      return false;
    }
    st = 1;
    scope.stack.push_back(decl.id);
    bool ok = decl.graph_file.empty() ? expand_plain(scope, decl) : expand_subgraph(scope, decl);
    scope.stack.pop_back();
    scope.state[decl.id] = 2;
    return ok;
  }

  bool expand_plain(Scope& scope, const NodeDecl& decl) {
    if (decl.type.empty() && decl.type_loc.line == 0) return false;  // neither type nor graph: reported by the parser
    const NodeType* type = reg_.find(decl.type);
    if (!type) {
      std::vector<std::string> ids;
      for (const auto& [id, t] : reg_.nodes()) ids.push_back(id);
      error(decl.type_loc, "unknown node type '" + decl.type + "'",
            did_you_mean(decl.type, ids, "run `morphflow nodes` to list the node types"));
      return false;
    }
    Instance inst;
    inst.id = scope.prefix + decl.id;
    inst.type = type;
    inst.loc = decl.loc;
    inst.inputs.resize(type->inputs.size());
    bool ok = true, bad_port = false;
    const std::string who = "node '" + inst.id + "' (" + type->id + ")";
    for (const auto& b : decl.in) {
      auto it = std::find_if(type->inputs.begin(), type->inputs.end(), [&](const PortSpec& p) { return p.name == b.port; });
      if (it == type->inputs.end()) {
        auto names = names_of(type->inputs);
        std::string all;
        for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
        error(b.port_loc, who + " has no input port '" + b.port + "'", did_you_mean(b.port, names, "its inputs are: " + all));
        ok = false;
        bad_port = true;
        continue;
      }
      std::string got;
      Source s = resolve(scope, b.source, b.loc, &got);
      if (!got.empty() && got != it->type) {
        error(b.loc, "type mismatch: input '" + b.port + "' of " + who + " takes " + it->type + " but '" + b.source +
                         "' is " + got,
              "connect an output of type " + it->type);
        ok = false;
        continue;
      }
      if (s.kind == Source::Kind::None) {
        ok = false;
        continue;
      }
      inst.inputs[it - type->inputs.begin()] = s;
    }
    for (std::size_t i = 0; i < type->inputs.size(); ++i)
      if (!bad_port && type->inputs[i].required && inst.inputs[i].kind == Source::Kind::None &&
          std::none_of(decl.in.begin(), decl.in.end(), [&](const PortBinding& b) { return b.port == type->inputs[i].name; })) {
        error(decl.loc, "required input '" + type->inputs[i].name + "' of " + who + " is not connected",
              "add it under 'in:', e.g. in: {" + type->inputs[i].name + ": SOURCE}");
        ok = false;
      }
    // Params: defaults, then the node's own, then the parent's (subgraph) overrides.
    for (const auto& spec : type->params) inst.params.push_back({spec.default_value, false, {}, {}});
    std::vector<RawParam> raw = decl.params;
    if (auto it = scope.param_overrides.find(decl.id); it != scope.param_overrides.end())
      raw.insert(raw.end(), it->second.begin(), it->second.end());
    bool any_bound = false;
    for (const auto& p : raw) {
      auto it = std::find_if(type->params.begin(), type->params.end(), [&](const ParamSpec& s) { return s.name == p.name; });
      if (it == type->params.end()) {
        std::vector<std::string> names;
        for (const auto& s : type->params) names.push_back(s.name);
        error(p.name_loc.file.empty() ? p.loc : p.name_loc, who + " has no param '" + p.name + "'",
              did_you_mean(p.name, names, "run `morphflow nodes " + type->id + "` to list its params"));
        ok = false;
        continue;
      }
      ParamSlot& slot = inst.params[it - type->params.begin()];
      if (p.bound) {
        if (it->kind != ParamKind::Float && it->kind != ParamKind::Int && it->kind != ParamKind::Bool) {
          error(p.loc, "param '" + p.name + "' of " + who + " is a " + kind_name(it->kind) + " and cannot be bound",
                "only number and bool params can take a value from an upstream output");
          ok = false;
          continue;
        }
        if (p.from.empty()) {  // a binding without 'from': reported by the parser
          ok = false;
          continue;
        }
        Source s = resolve(scope, p.from, p.loc);
        if (s.kind != Source::Kind::NodeOutput) {
          if (s.kind == Source::Kind::GraphInput)
            error(p.loc, "param '" + p.name + "' is bound to a graph input", "bind it to a node's scalars output: {from: node.port}");
          ok = false;
          continue;
        }
        slot = {it->default_value, true, s, p.key};
        any_bound = true;
        continue;
      }
      std::string why;
      auto v = parse_param(*it, p.text, why);
      if (!v) {
        error(p.loc, "param '" + p.name + "' of " + who + ": " + why, "it takes a " + std::string(kind_name(it->kind)));
        ok = false;
        continue;
      }
      if (auto bad = check_param(*it, *v)) {
        std::string help = it->doc;
        if (!it->unit.empty()) help = "in " + it->unit + ": " + help;
        error(p.loc, "param '" + p.name + "' of " + who + " = " + param_text(*v) + " " + *bad, help);
        ok = false;
        continue;
      }
      slot = {*v, false, {}, {}};
    }
    if (ok && !any_bound && type->check) {
      std::vector<ParamValue> values;
      for (const auto& s : inst.params) values.push_back(s.literal);
      auto [message, help] = type->check(values);
      if (!message.empty()) {
        error(decl.loc, who + ": " + message, help);
        ok = false;
      }
    }
    if (!ok) {
      for (const auto& p : type->outputs) scope.failed[decl.id][p.name] = p.type;
      return false;
    }
    int index = add_instance(std::move(inst));
    auto& outs = scope.outputs[decl.id];
    for (std::size_t p = 0; p < type->outputs.size(); ++p)
      outs[type->outputs[p].name] = {Source::Kind::NodeOutput, index, static_cast<int>(p)};
    return true;
  }

  bool expand_subgraph(Scope& scope, const NodeDecl& decl) {
    fs::path file = fs::weakly_canonical(scope.doc->file.parent_path() / decl.graph_file);
    if (std::count(scope.files.begin(), scope.files.end(), file)) {
      error(decl.type_loc, "graph '" + decl.graph_file + "' includes itself", "a subgraph cannot contain its own file");
      return false;
    }
    if (!fs::exists(file)) {
      error(decl.type_loc, "subgraph file '" + decl.graph_file + "' does not exist: " + file.string(),
            "the path is relative to the graph file that uses it");
      return false;
    }
    const GraphDoc& sub = doc_for(file);
    if (sub.unreadable) return false;  // its syntax error is reported, and nothing else can be checked
    Scope inner;
    inner.doc = &sub;
    inner.prefix = scope.prefix + decl.id + "/";
    inner.files = scope.files;
    inner.files.push_back(file);
    bool ok = true, bad_port = false;
    for (const auto& b : decl.in) {
      auto it = std::find_if(sub.inputs.begin(), sub.inputs.end(), [&](const InputDecl& d) { return d.name == b.port; });
      if (it == sub.inputs.end()) {
        std::vector<std::string> names;
        for (const auto& d : sub.inputs) names.push_back(d.name);
        error(b.port_loc, "subgraph '" + decl.graph_file + "' has no input '" + b.port + "'", did_you_mean(b.port, names, "see its 'inputs'"));
        ok = false;
        bad_port = true;
        continue;
      }
      Source s = resolve(scope, b.source, b.loc);
      if (s.kind == Source::Kind::None) {
        ok = false;
        continue;
      }
      if (pipe_.source_type(s) != it->type) {
        error(b.loc, "type mismatch: input '" + b.port + "' of subgraph node '" + decl.id + "' takes " + it->type +
                         " but '" + b.source + "' is " + pipe_.source_type(s),
              "connect an output of type " + it->type);
        ok = false;
        continue;
      }
      inner.inputs[b.port] = s;
    }
    for (const auto& d : sub.inputs) {
      if (inner.inputs.count(d.name)) continue;
      // Connected to a bad source, or probably meant by a misspelt port: already reported.
      if (std::any_of(decl.in.begin(), decl.in.end(), [&](const PortBinding& b) { return b.port == d.name; })) continue;
      if (d.default_path.empty()) {
        if (bad_port) {
          ok = false;
          continue;
        }
        error(decl.loc, "input '" + d.name + "' of subgraph node '" + decl.id + "' is not connected",
              "add it under 'in:' (its type is " + d.type + ")");
        ok = false;
        continue;
      }
      fs::path path = fs::weakly_canonical(sub.file.parent_path() / d.default_path);
      if (!fs::exists(path)) {
        error(d.path_loc, "default file of input '" + d.name + "' does not exist: " + path.string(),
              "connect the input in the parent graph or fix the path");
        ok = false;
        continue;
      }
      inner.inputs[d.name] = {Source::Kind::GraphInput, input_slot(d.name, d.type, path, d.options), -1};
    }
    for (const auto& p : decl.params) {
      auto [node, param] = split_last_dot(p.name);
      if (param.empty() || !sub.find_node(node)) {
        std::vector<std::string> ids;
        for (const auto& n : sub.nodes) ids.push_back(n.id);
        error(p.name_loc.file.empty() ? p.loc : p.name_loc,
              "param '" + p.name + "' of subgraph node '" + decl.id + "' names no node of '" + decl.graph_file + "'",
              "write NODE.PARAM; its nodes are: " + [&] { std::string s; for (auto& i : ids) s += (s.empty() ? "" : ", ") + i; return s; }());
        ok = false;
        continue;
      }
      RawParam q = p;
      q.name = param;
      inner.param_overrides[node].push_back(q);
    }
    if (!ok) return false;
    for (const auto& n : sub.nodes) ok = expand_node(inner, n) && ok;
    auto& outs = scope.outputs[decl.id];
    for (const auto& o : sub.outputs) {
      Source s = resolve(inner, o.from, o.from_loc);
      if (s.kind == Source::Kind::None) ok = false;
      else outs[o.name] = s;
    }
    return ok;
  }

  // Adds an instance, or returns the identical one already there (same type, params and sources).
  int add_instance(Instance inst) {
    std::string sig = inst.id + "|" + inst.type->id;
    for (const auto& s : inst.inputs) sig += "|" + std::to_string(int(s.kind)) + ":" + std::to_string(s.index) + ":" + std::to_string(s.port);
    for (const auto& p : inst.params)
      sig += p.bound ? "|@" + std::to_string(p.from.index) + ":" + std::to_string(p.from.port) + ":" + p.key
                     : "|=" + std::to_string(p.literal.index()) + param_text(p.literal);
    auto it = signatures_.find(sig);
    if (it != signatures_.end()) {
      pipe_.nodes[it->second].variants.push_back(variant_);
      return it->second;
    }
    inst.variants = {variant_};
    pipe_.nodes.push_back(std::move(inst));
    int index = static_cast<int>(pipe_.nodes.size() - 1);
    signatures_[sig] = index;
    return index;
  }

  void set_variant(const std::string& name) { variant_ = name; }
  std::map<fs::path, GraphDoc>& docs() { return docs_; }

 private:
  const Registry& reg_;
  Pipeline& pipe_;
  std::vector<Diagnostic>& diags_;
  std::map<fs::path, GraphDoc> docs_;
  std::map<std::string, int> signatures_;
  std::string variant_;
};

// Applies a variant's changes to a copy of the document.
GraphDoc apply_variant(const GraphDoc& base, const VariantDecl& var, std::vector<Diagnostic>& diags) {
  GraphDoc doc = base;
  for (const auto& c : var.changes) {
    auto it = std::find_if(doc.nodes.begin(), doc.nodes.end(), [&](const NodeDecl& n) { return n.id == c.node; });
    if (it == doc.nodes.end()) {
      std::vector<std::string> ids;
      for (const auto& n : doc.nodes) ids.push_back(n.id);
      diags.push_back({c.loc, "variant '" + var.name + "' changes unknown node '" + c.node + "'",
                       did_you_mean(c.node, ids, "name a node under 'nodes'")});
      continue;
    }
    if (!c.type.empty()) {
      it->type = c.type;
      it->graph_file.clear();
      it->type_loc = c.loc;
      it->params.clear();
    }
    for (const auto& p : c.params) {
      auto same = std::find_if(it->params.begin(), it->params.end(), [&](const RawParam& q) { return q.name == p.name; });
      if (same != it->params.end()) *same = p;
      else it->params.push_back(p);
    }
  }
  return doc;
}

fs::path with_variant_folder(const fs::path& path, const std::string& variant) {
  return path.parent_path() / variant / path.filename();
}

}  // namespace

Pipeline load_pipeline(const Registry& registry, const fs::path& graph_file, const Overrides& overrides) {
  std::vector<Diagnostic> diags;
  Pipeline pipe;
  pipe.graph_file = fs::weakly_canonical(fs::absolute(graph_file));
  GraphDoc doc = parse_graph_file(pipe.graph_file, diags);
  const SourceLoc cli{"command line", 0, 0};

  // --set node.param=value applies to the graph as written and so to every variant.
  for (const auto& [target, value] : overrides.set) {
    auto [node, param] = split_first_dot(target);
    auto it = std::find_if(doc.nodes.begin(), doc.nodes.end(), [&](const NodeDecl& n) { return n.id == node; });
    if (param.empty() || it == doc.nodes.end()) {
      std::vector<std::string> ids;
      for (const auto& n : doc.nodes) ids.push_back(n.id);
      diags.push_back({cli, "--set " + target + ": no node '" + node + "'", did_you_mean(node, ids, "write --set NODE.PARAM=VALUE")});
      continue;
    }
    RawParam p{param, {"--set " + target, 0, 0}, false, {}, {}, value};
    auto same = std::find_if(it->params.begin(), it->params.end(), [&](const RawParam& q) { return q.name == param; });
    if (same != it->params.end()) *same = p;
    else it->params.push_back(p);
  }

  // Variants: the graph as written ("base"), the declared ones, then each --sweep multiplies them.
  std::vector<VariantDecl> variants{VariantDecl{"base", {}, {}}};
  variants.insert(variants.end(), doc.variants.begin(), doc.variants.end());
  for (const auto& [target, values] : overrides.sweeps) {
    auto [node, param] = split_first_dot(target);
    std::string why;
    std::vector<std::string> items;
    {
      std::string item;
      for (char ch : values + ",") {
        if (ch == ',') {
          if (!item.empty()) items.push_back(item);
          item.clear();
        } else item += ch;
      }
    }
    if (param.empty() || items.empty()) {
      diags.push_back({cli, "--sweep " + target + "=" + values + " is malformed", "write --sweep NODE.PARAM=V1,V2,..."});
      continue;
    }
    std::vector<VariantDecl> swept;
    for (const auto& v : variants)
      for (const auto& item : items) {
        VariantDecl s = v;
        s.name = (v.name == "base" ? "" : v.name + ",") + target + "=" + item;
        s.changes.push_back({node, "", {RawParam{param, {"--sweep " + target, 0, 0}, false, {}, {}, item}}, {"--sweep " + target, 0, 0}});
        swept.push_back(std::move(s));
      }
    variants = std::move(swept);
  }

  Expander ex(registry, pipe, diags);
  const fs::path dir = pipe.graph_file.parent_path();
  // Graph inputs (shared by all variants).
  std::map<std::string, Source> top_inputs;
  for (const auto& in : doc.inputs) {
    if (in.type.empty()) continue;  // no type: reported by the parser
    if (!registry.find_type(in.type)) {
      std::vector<std::string> names;
      for (const auto& [n, t] : registry.types()) names.push_back(n);
      diags.push_back({in.loc, "input '" + in.name + "' has unknown type '" + in.type + "'", did_you_mean(in.type, names, "see `morphflow nodes --json` for types")});
      continue;
    }
    fs::path path;
    SourceLoc where = in.path_loc.line ? in.path_loc : in.loc;
    if (auto it = overrides.inputs.find(in.name); it != overrides.inputs.end()) {
      path = fs::absolute(it->second);
      where = {"--input " + in.name, 0, 0};
    } else if (!in.default_path.empty()) {
      path = dir / in.default_path;
    } else {
      diags.push_back({in.loc, "graph input '" + in.name + "' has no file", "pass --input " + in.name + "=PATH or give it a 'default:'"});
      continue;
    }
    path = fs::weakly_canonical(path);
    if (!fs::exists(path)) {
      diags.push_back({where, "input file of '" + in.name + "' does not exist: " + path.string(), "check the path, or pass --input " + in.name + "=PATH"});
      continue;
    }
    if (!registry.reader_for(in.type, path)) {
      std::string exts;
      for (const auto& r : registry.readers())
        if (r.type == in.type)
          for (const auto& e : r.extensions) exts += (exts.empty() ? "" : ", ") + e;
      diags.push_back({where, "no reader for " + in.type + " files like '" + path.filename().string() + "'", "readable extensions for " + in.type + ": " + exts});
      continue;
    }
    top_inputs[in.name] = {Source::Kind::GraphInput, ex.input_slot(in.name, in.type, path, in.options), -1};
  }
  for (const auto& [name, path] : overrides.inputs)
    if (std::none_of(doc.inputs.begin(), doc.inputs.end(), [&](const InputDecl& d) { return d.name == name; }))
      diags.push_back({cli, "--input " + name + ": the graph has no input '" + name + "'", "see the graph's 'inputs'"});
  for (const auto& [name, path] : overrides.outputs)
    if (std::none_of(doc.outputs.begin(), doc.outputs.end(), [&](const OutputDecl& d) { return d.name == name; }))
      diags.push_back({cli, "--output " + name + ": the graph has no output '" + name + "'", "see the graph's 'outputs'"});

  for (const auto& var : variants) {
    ex.set_variant(var.name);
    pipe.variants.push_back(var.name);
    GraphDoc vdoc = apply_variant(doc, var, diags);
    Expander::Scope scope;
    scope.doc = &vdoc;
    scope.inputs = top_inputs;
    scope.files = {pipe.graph_file};
    for (const auto& in : doc.inputs)
      if (!scope.inputs.count(in.name)) scope.inputs[in.name] = {};  // reported above; avoid a second error
    for (const auto& n : vdoc.nodes) ex.expand_node(scope, n);
    for (const auto& o : vdoc.outputs) {
      if (o.from.empty()) continue;  // no 'from': reported by the parser
      Source s = ex.resolve(scope, o.from, o.from_loc);
      if (s.kind == Source::Kind::None) continue;
      OutputSlot slot{o.name, var.name, s, {}};
      if (auto it = overrides.outputs.find(o.name); it != overrides.outputs.end()) slot.path = fs::absolute(it->second);
      else if (!o.path.empty()) slot.path = dir / o.path;
      if (!slot.path.empty()) {
        if (variants.size() > 1) slot.path = with_variant_folder(slot.path, var.name);
        slot.path = fs::weakly_canonical(slot.path);
        auto type = pipe.source_type(s);
        if (!registry.writer_for(type, slot.path)) {
          std::string exts;
          for (const auto& w : registry.writers())
            if (w.type == type)
              for (const auto& e : w.extensions) exts += (exts.empty() ? "" : ", ") + e;
          diags.push_back({o.loc, "no writer for " + type + " files like '" + slot.path.filename().string() + "'",
                           "writable extensions for " + type + ": " + exts});
          continue;
        }
      }
      pipe.outputs.push_back(std::move(slot));
    }
  }
  // The same mistake is found once per variant; report it once.
  std::vector<Diagnostic> unique;
  std::set<std::string> seen;
  for (auto& d : diags)
    if (seen.insert(d.str()).second) unique.push_back(std::move(d));
  if (!unique.empty()) throw GraphError(std::move(unique));
  return pipe;
}

}  // namespace mf
