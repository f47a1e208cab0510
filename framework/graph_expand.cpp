#include "framework/graph_expand.h"

#include <algorithm>

namespace mf::detail {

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

void Expander::error(const SourceLoc& loc, std::string message, std::string help) {
  diags_.push_back({loc, std::move(message), std::move(help)});
}

const GraphDoc& Expander::doc_for(const fs::path& file) {
  auto it = docs_.find(file);
  if (it == docs_.end()) it = docs_.emplace(file, parse_graph_file(file, diags_)).first;
  return it->second;
}

int Expander::input_slot(const std::string& name, const std::string& type, const fs::path& path, const ReadOptions& options,
                          const SourceLoc& path_loc) {
  for (std::size_t i = 0; i < pipe_.inputs.size(); ++i) {
    const auto& s = pipe_.inputs[i];
    if (s.path == path && s.type == type && s.options == options) return static_cast<int>(i);
  }
  pipe_.inputs.push_back({name, type, path, options, path_loc});
  return static_cast<int>(pipe_.inputs.size() - 1);
}

Source Expander::resolve(Scope& scope, const std::string& text, const SourceLoc& loc, std::string* type) {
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

bool Expander::expand_node(Scope& scope, const NodeDecl& decl) {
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

bool Expander::expand_plain(Scope& scope, const NodeDecl& decl) {
  const NodeType* type = find_type(decl);
  if (!type) return false;
  Instance inst;
  inst.id = scope.prefix + decl.id;
  inst.type = type;
  inst.loc = decl.loc;
  const std::string who = "node '" + inst.id + "' (" + type->id + ")";
  bool ok = connect_inputs(scope, decl, inst, who);
  ok = set_params(scope, decl, inst, who) && ok;
  ok = ok && check_params(decl, inst, who);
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

const NodeType* Expander::find_type(const NodeDecl& decl) {
  if (decl.type.empty() && decl.type_loc.line == 0) return nullptr;  // neither type nor graph: reported by the parser
  const NodeType* type = reg_.find(decl.type);
  if (!type) {
    std::vector<std::string> ids;
    for (const auto& [id, t] : reg_.nodes()) ids.push_back(id);
    error(decl.type_loc, "unknown node type '" + decl.type + "'",
          did_you_mean(decl.type, ids, "run `morphflow nodes` to list the node types"));
  }
  return type;
}

bool Expander::absent_input(const Scope& scope, const PortBinding& b, const std::string& port_type, const std::string& who) {
  if (!scope.absent.count(b.source)) return false;
  for (const auto& d : scope.doc->inputs)
    if (d.name == b.source && !d.type.empty() && d.type != port_type)
      error(b.loc, "type mismatch: input '" + b.port + "' of " + who + " takes " + port_type + " but '" + b.source + "' is " + d.type,
            "connect an input of type " + port_type);
  return true;
}

// Resolves each `in:` binding to a source of the port's type, then reports required ports left open.
bool Expander::connect_inputs(Scope& scope, const NodeDecl& decl, Instance& inst, const std::string& who) {
  const auto& ports = inst.type->inputs;
  inst.inputs.resize(ports.size());
  bool ok = true, bad_port = false;
  for (const auto& b : decl.in) {
    auto it = std::find_if(ports.begin(), ports.end(), [&](const PortSpec& p) { return p.name == b.port; });
    if (it == ports.end()) {
      auto names = names_of(ports);
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      error(b.port_loc, who + " has no input port '" + b.port + "'", did_you_mean(b.port, names, "its inputs are: " + all));
      ok = false;
      bad_port = true;
      continue;
    }
    if (absent_input(scope, b, it->type, who)) {
      if (it->required) {
        error(b.loc, "required input '" + b.port + "' of " + who + " is fed by optional graph input '" + b.source +
                         "', which has no file in this run",
              "pass --input " + b.source + "=PATH, or give the input a 'default:'");
        ok = false;
      }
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
    inst.inputs[it - ports.begin()] = s;
  }
  // A misspelt port probably meant the missing one: that is reported already.
  if (bad_port) return false;
  for (std::size_t i = 0; i < ports.size(); ++i)
    if (ports[i].required && inst.inputs[i].kind == Source::Kind::None &&
        std::none_of(decl.in.begin(), decl.in.end(), [&](const PortBinding& b) { return b.port == ports[i].name; })) {
      error(decl.loc, "required input '" + ports[i].name + "' of " + who + " is not connected",
            "add it under 'in:', e.g. in: {" + ports[i].name + ": SOURCE}");
      ok = false;
    }
  return ok;
}

// Params: defaults, then the node's own, then the parent's (subgraph) overrides.
bool Expander::set_params(Scope& scope, const NodeDecl& decl, Instance& inst, const std::string& who) {
  const auto& specs = inst.type->params;
  for (const auto& spec : specs) inst.params.push_back({spec.default_value, false, {}, {}});
  std::vector<RawParam> raw = decl.params;
  if (auto it = scope.param_overrides.find(decl.id); it != scope.param_overrides.end())
    raw.insert(raw.end(), it->second.begin(), it->second.end());
  bool ok = true;
  for (const auto& p : raw) {
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == p.name; });
    if (it == specs.end()) {
      std::vector<std::string> names;
      for (const auto& s : specs) names.push_back(s.name);
      error(p.name_loc.file.empty() ? p.loc : p.name_loc, who + " has no param '" + p.name + "'",
            did_you_mean(p.name, names, "run `morphflow nodes " + inst.type->id + "` to list its params"));
      ok = false;
      continue;
    }
    ParamSlot& slot = inst.params[it - specs.begin()];
    ok = (p.bound ? bind_param(scope, p, *it, slot, who) : literal_param(p, *it, slot, who)) && ok;
  }
  return ok;
}

bool Expander::bind_param(Scope& scope, const RawParam& p, const ParamSpec& spec, ParamSlot& slot, const std::string& who) {
  if (spec.kind != ParamKind::Float && spec.kind != ParamKind::Int && spec.kind != ParamKind::Bool) {
    error(p.loc, "param '" + p.name + "' of " + who + " is a " + kind_name(spec.kind) + " and cannot be bound",
          "only number and bool params can take a value from an upstream output");
    return false;
  }
  if (p.from.empty()) return false;  // a binding without 'from': reported by the parser
  Source s = resolve(scope, p.from, p.loc);
  if (s.kind != Source::Kind::NodeOutput) {
    if (s.kind == Source::Kind::GraphInput || scope.absent.count(p.from))
      error(p.loc, "param '" + p.name + "' is bound to a graph input", "bind it to a node's scalars output: {from: node.port}");
    return false;
  }
  slot = {spec.default_value, true, s, p.key};
  return true;
}

bool Expander::literal_param(const RawParam& p, const ParamSpec& spec, ParamSlot& slot, const std::string& who) {
  std::string why;
  auto v = parse_param(spec, p.text, why);
  if (!v) {
    error(p.loc, "param '" + p.name + "' of " + who + ": " + why, "it takes a " + std::string(kind_name(spec.kind)));
    return false;
  }
  if (auto bad = check_param(spec, *v)) {
    std::string help = spec.doc;
    if (!spec.unit.empty()) help = "in " + spec.unit + ": " + help;
    error(p.loc, "param '" + p.name + "' of " + who + " = " + param_text(*v) + " " + *bad, help);
    return false;
  }
  slot = {*v, false, {}, {}};
  return true;
}

// The node's cross-param check on what is known now: bound params are marked unknown (the executor
// checks again once their values are known, see validate_bound_params).
bool Expander::check_params(const NodeDecl& decl, const Instance& inst, const std::string& who) {
  if (!inst.type->check) return true;
  std::vector<ParamValue> values;
  std::vector<bool> known;
  for (const auto& s : inst.params) {
    values.push_back(s.literal);
    known.push_back(!s.bound);
  }
  auto [message, help] = inst.type->check(values, known);
  if (message.empty()) return true;
  error(decl.loc, who + ": " + message, help);
  return false;
}

bool Expander::expand_subgraph(Scope& scope, const NodeDecl& decl) {
  std::string bad;
  fs::path file = resolve_path(scope.doc->file.parent_path() / decl.graph_file, bad);
  if (!bad.empty()) {
    error(decl.type_loc, "subgraph file '" + decl.graph_file + "' cannot be used: " + bad, "the path is relative to the graph file that uses it");
    return false;
  }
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
  std::map<std::string, const PortBinding*> fed_by_absent;  // bound to an absent optional input: as if left unconnected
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
    if (absent_input(scope, b, it->type, "subgraph node '" + decl.id + "'")) {
      fed_by_absent[b.port] = &b;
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
    if (!fed_by_absent.count(d.name) &&
        std::any_of(decl.in.begin(), decl.in.end(), [&](const PortBinding& b) { return b.port == d.name; }))
      continue;
    if (d.default_path.empty() && d.optional) {
      inner.inputs[d.name] = {};
      inner.absent.insert(d.name);
      continue;
    }
    if (d.default_path.empty()) {
      if (auto f = fed_by_absent.find(d.name); f != fed_by_absent.end()) {
        error(f->second->loc, "input '" + d.name + "' of subgraph node '" + decl.id + "' is fed by optional graph input '" +
                                  f->second->source + "', which has no file in this run",
              "pass --input " + f->second->source + "=PATH, or mark '" + d.name + "' optional in " + decl.graph_file);
        ok = false;
        continue;
      }
      if (bad_port) {
        ok = false;
        continue;
      }
      error(decl.loc, "input '" + d.name + "' of subgraph node '" + decl.id + "' is not connected",
            "add it under 'in:' (its type is " + d.type + ")");
      ok = false;
      continue;
    }
    std::string bad;
    fs::path path = resolve_path(sub.file.parent_path() / d.default_path, bad);
    if (!bad.empty()) {
      error(d.path_loc, "default file of input '" + d.name + "' cannot be used: " + bad, "connect the input in the parent graph or fix the path");
      ok = false;
      continue;
    }
    if (!fs::exists(path)) {
      error(d.path_loc, "default file of input '" + d.name + "' does not exist: " + path.string(),
            "connect the input in the parent graph or fix the path");
      ok = false;
      continue;
    }
    inner.inputs[d.name] = {Source::Kind::GraphInput, input_slot(d.name, d.type, path, d.options, d.path_loc), -1};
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

int Expander::add_instance(Instance inst) {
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

}  // namespace mf::detail
