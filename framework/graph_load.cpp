// GraphDoc -> Pipeline: applies overrides and variants, inlines subgraphs, resolves and type-checks every
// connection and param, and merges identical instances across variants so shared prefixes run once.
#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "framework/graph.h"
#include "framework/graph_doc.h"
#include "framework/graph_expand.h"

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

// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  for (char ch : text + ",") {
    if (ch != ',') item += ch;
    else if (!item.empty()) items.push_back(std::exchange(item, {}));
  }
  return items;
}

// The same file: the same inode when both exist (hard links, symlinks), else the same normalised path.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return a == b;
}

std::string extensions_of(const std::vector<std::string>& extensions, std::string list = {}) {
  for (const auto& e : extensions) list += (list.empty() ? "" : ", ") + e;
  return list;
}

const SourceLoc kCommandLine{"command line", 0, 0};

// load_pipeline's phases, in order: overrides on the document, the variants, the graph inputs, each
// variant's nodes and outputs, the output paths against the inputs and each other.
class Loader {
 public:
  Loader(const Registry& registry, const fs::path& graph_file, const Overrides& overrides)
      : reg_(registry), overrides_(overrides), ex_(registry, pipe_, diags_) {
    std::string ignored;  // a graph file the system cannot resolve fails to open, with the system's reason
    pipe_.graph_file = resolve_path(graph_file, ignored);
    doc_ = parse_graph_file(pipe_.graph_file, diags_);
  }

  Pipeline load() {
    apply_sets();
    pipe_.better = doc_.better;
    const auto variants = expand_sweeps();
    resolve_inputs();
    check_override_names();
    for (const auto& var : variants) expand_variant(var, variants.size() > 1);
    check_output_paths();
    // The same mistake is found once per variant; report it once.
    std::vector<Diagnostic> unique;
    std::set<std::string> seen;
    for (auto& d : diags_)
      if (seen.insert(d.str()).second) unique.push_back(std::move(d));
    if (!unique.empty()) throw GraphError(std::move(unique));
    return std::move(pipe_);
  }

 private:
  // --set node.param=value applies to the graph as written and so to every variant.
  void apply_sets() {
    for (const auto& [target, value] : overrides_.set) {
      auto [node, param] = split_first_dot(target);
      auto it = std::find_if(doc_.nodes.begin(), doc_.nodes.end(), [&](const NodeDecl& n) { return n.id == node; });
      if (param.empty() || it == doc_.nodes.end()) {
        std::vector<std::string> ids;
        for (const auto& n : doc_.nodes) ids.push_back(n.id);
        diags_.push_back({kCommandLine, "--set " + target + ": no node '" + node + "'",
                          did_you_mean(node, ids, "write --set NODE.PARAM=VALUE")});
        continue;
      }
      RawParam p{param, {"--set " + target, 0, 0}, false, {}, {}, value, {}};
      auto same = std::find_if(it->params.begin(), it->params.end(), [&](const RawParam& q) { return q.name == param; });
      if (same != it->params.end()) *same = p;
      else it->params.push_back(p);
    }
  }

  // Variants: the graph as written ("base"), the declared ones, then each --sweep multiplies them.
  std::vector<VariantDecl> expand_sweeps() {
    std::vector<VariantDecl> variants{VariantDecl{"base", {}, {}}};
    variants.insert(variants.end(), doc_.variants.begin(), doc_.variants.end());
    for (const auto& [target, values] : overrides_.sweeps) {
      auto [node, param] = split_first_dot(target);
      const auto items = split_list(values);
      if (param.empty() || items.empty()) {
        diags_.push_back({kCommandLine, "--sweep " + target + "=" + values + " is malformed", "write --sweep NODE.PARAM=V1,V2,..."});
        continue;
      }
      const SourceLoc where{"--sweep " + target, 0, 0};
      std::vector<VariantDecl> swept;
      for (const auto& v : variants)
        for (const auto& item : items) {
          VariantDecl s = v;
          s.name = (v.name == "base" ? "" : v.name + ",") + target + "=" + item;
          s.changes.push_back({node, "", {RawParam{param, where, false, {}, {}, item, {}}}, where});
          swept.push_back(std::move(s));
        }
      variants = std::move(swept);
    }
    return variants;
  }

  // Graph inputs (shared by all variants): a known type, an existing file, a reader for it.
  void resolve_inputs() {
    for (const auto& in : doc_.inputs) {
      if (in.type.empty()) continue;  // no type: reported by the parser
      if (!reg_.find_type(in.type)) {
        std::vector<std::string> names;
        for (const auto& [n, t] : reg_.types()) names.push_back(n);
        diags_.push_back({in.loc, "input '" + in.name + "' has unknown type '" + in.type + "'",
                          did_you_mean(in.type, names, "see `morphflow nodes --json` for types")});
        continue;
      }
      SourceLoc where = in.path_loc.line ? in.path_loc : in.loc;
      fs::path path;
      if (auto it = overrides_.inputs.find(in.name); it != overrides_.inputs.end()) {
        path = fs::absolute(it->second);
        where = {"--input " + in.name, 0, 0};
      } else if (!in.default_path.empty()) {
        path = pipe_.graph_file.parent_path() / in.default_path;
      } else if (in.optional) {
        absent_.insert(in.name);
        continue;
      } else {
        diags_.push_back({in.loc, "graph input '" + in.name + "' has no file", "pass --input " + in.name + "=PATH or give it a 'default:'"});
        continue;
      }
      std::string bad;
      path = resolve_path(path, bad);
      if (!bad.empty()) {
        diags_.push_back({where, "input path of '" + in.name + "' cannot be used: " + bad + ": " + path.string(),
                          "check the path, or pass --input " + in.name + "=PATH"});
        continue;
      }
      if (!fs::exists(path)) {
        diags_.push_back({where, "input file of '" + in.name + "' does not exist: " + path.string(),
                          "check the path, or pass --input " + in.name + "=PATH"});
        continue;
      }
      if (!reg_.reader_for(in.type, path)) {
        std::string exts;
        for (const auto& r : reg_.readers())
          if (r.type == in.type) exts = extensions_of(r.extensions, exts);
        diags_.push_back({where, "no reader for " + in.type + " files like '" + path.filename().string() + "'",
                          "readable extensions for " + in.type + ": " + exts});
        continue;
      }
      top_inputs_[in.name] = {Source::Kind::GraphInput, ex_.input_slot(in.name, in.type, path, in.options, where), -1};
    }
  }

  void check_override_names() {
    for (const auto& [name, path] : overrides_.inputs)
      if (std::none_of(doc_.inputs.begin(), doc_.inputs.end(), [&](const InputDecl& d) { return d.name == name; }))
        diags_.push_back({kCommandLine, "--input " + name + ": the graph has no input '" + name + "'", "see the graph's 'inputs'"});
    for (const auto& [name, path] : overrides_.outputs)
      if (std::none_of(doc_.outputs.begin(), doc_.outputs.end(), [&](const OutputDecl& d) { return d.name == name; }))
        diags_.push_back({kCommandLine, "--output " + name + ": the graph has no output '" + name + "'", "see the graph's 'outputs'"});
  }

  void expand_variant(const VariantDecl& var, bool several) {
    ex_.set_variant(var.name);
    pipe_.variants.push_back(var.name);
    GraphDoc vdoc = apply_variant(doc_, var, diags_);
    Expander::Scope scope;
    scope.doc = &vdoc;
    scope.inputs = top_inputs_;
    scope.absent = absent_;
    scope.files = {pipe_.graph_file};
    for (const auto& in : doc_.inputs)
      if (!scope.inputs.count(in.name)) scope.inputs[in.name] = {};  // reported above; avoid a second error
    for (const auto& n : vdoc.nodes) ex_.expand_node(scope, n);
    for (const auto& o : vdoc.outputs) add_output(scope, o, var.name, several);
  }

  void add_output(Expander::Scope& scope, const OutputDecl& o, const std::string& variant, bool several) {
    if (o.from.empty()) return;  // no 'from': reported by the parser
    if (scope.absent.count(o.from)) {
      diags_.push_back({o.from_loc, "output '" + o.name + "' comes from optional input '" + o.from + "', which has no file in this run",
                        "pass --input " + o.from + "=PATH, or take the output from a node"});
      return;
    }
    Source s = ex_.resolve(scope, o.from, o.from_loc);
    if (s.kind == Source::Kind::None) return;
    OutputSlot slot{o.name, variant, s, {}, o.path_loc};
    if (auto it = overrides_.outputs.find(o.name); it != overrides_.outputs.end()) {
      slot.path = fs::absolute(it->second);
      slot.path_loc = {"--output " + o.name, 0, 0};
    } else if (!o.path.empty()) {
      slot.path = pipe_.graph_file.parent_path() / o.path;
    }
    if (!slot.path.empty()) {
      if (several) slot.path = with_variant_folder(slot.path, variant);
      std::string bad;
      slot.path = resolve_path(slot.path, bad);
      if (!bad.empty()) {
        diags_.push_back({slot.path_loc, "output path of '" + o.name + "' cannot be used: " + bad + ": " + slot.path.string(),
                          "give a shorter or valid path, or pass --output " + o.name + "=PATH"});
        return;
      }
      auto type = pipe_.source_type(s);
      if (!reg_.writer_for(type, slot.path)) {
        std::string exts;
        for (const auto& w : reg_.writers())
          if (w.type == type) exts = extensions_of(w.extensions, exts);
        diags_.push_back({o.loc, "no writer for " + type + " files like '" + slot.path.filename().string() + "'",
                          "writable extensions for " + type + ": " + exts});
        return;
      }
    }
    pipe_.outputs.push_back(std::move(slot));
  }

  // Writing an output over one of the run's input files would destroy data the user still has only
  // there (and what later runs read), and two outputs on one path would keep only the last written.
  void check_output_paths() {
    const auto& outs = pipe_.outputs;
    for (std::size_t i = 0; i < outs.size(); ++i) {
      const auto& o = outs[i];
      if (o.path.empty()) continue;
      bool over_input = false;
      for (const auto& in : pipe_.inputs)
        if (same_file(o.path, in.path)) {
          over_input = true;
          diags_.push_back({o.path_loc,
                            "output '" + o.name + "' would overwrite the file of input '" + in.name + "' (" +
                                in.path_loc.str() + "): " + o.path.string() +
                                (o.path == in.path ? "" : " is " + in.path.string()),
                            "give output '" + o.name + "' another path (in the graph, or --output " + o.name +
                                "=PATH): a run never replaces its own inputs"});
        }
      for (std::size_t j = 0; j < i && !over_input; ++j)
        if (!outs[j].path.empty() && same_file(o.path, outs[j].path)) {
          diags_.push_back({o.path_loc,
                            "output '" + o.name + "' would write the same file as output '" + outs[j].name + "' (" +
                                outs[j].path_loc.str() + "): " + o.path.string(),
                            "give every output its own path"});
          break;
        }
    }
  }

  const Registry& reg_;
  const Overrides& overrides_;
  std::vector<Diagnostic> diags_;
  Pipeline pipe_;
  Expander ex_;
  GraphDoc doc_;
  std::map<std::string, Source> top_inputs_;
  std::set<std::string> absent_;  // optional inputs this run gives no file
};

}  // namespace

Pipeline load_pipeline(const Registry& registry, const fs::path& graph_file, const Overrides& overrides) {
  return Loader(registry, graph_file, overrides).load();
}

std::vector<std::string> plan_outputs(const Pipeline& pipe) {
  std::vector<std::string> lines;
  for (const auto& o : pipe.outputs)
    if (!o.path.empty())
      lines.push_back("write  " + o.name + (pipe.variants.size() > 1 ? " (" + o.variant + ")" : "") + " -> " + o.path.string());
  return lines;
}

void validate_bound_params(const Pipeline& pipe, int instance, const std::vector<ParamValue>& values) {
  const Instance& inst = pipe.nodes[instance];
  const bool any_bound = std::any_of(inst.params.begin(), inst.params.end(), [](const ParamSlot& s) { return s.bound; });
  if (!inst.type->check || !any_bound) return;  // already checked whole at load time
  auto [message, help] = inst.type->check(values, {});
  if (message.empty()) return;
  std::string bound;
  for (std::size_t p = 0; p < inst.params.size(); ++p) {
    const auto& slot = inst.params[p];
    if (!slot.bound) continue;
    const auto& src = pipe.nodes[slot.from.index];
    bound += (bound.empty() ? "" : ", ") + inst.type->params[p].name + " = " + param_text(values[p]) + " from " + src.id +
             "." + src.type->outputs[slot.from.port].name;
  }
  throw Error(message + " (bound: " + bound + ")", help);
}

}  // namespace mf
