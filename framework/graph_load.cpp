// GraphDoc -> Pipeline: applies overrides and variants, inlines subgraphs, resolves and type-checks every
// connection and param, and merges identical instances across variants so shared prefixes run once.
#include <algorithm>
#include <functional>
#include <map>
#include <set>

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
