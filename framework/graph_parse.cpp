// YAML -> GraphDoc with a location on everything, so later errors can say file:line:column.
#include "framework/graph_doc.h"

#include <algorithm>
#include <map>
#include <yaml-cpp/yaml.h>

namespace mf::detail {

const NodeDecl* GraphDoc::find_node(const std::string& id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}

namespace {

const char* kGraphShape =
    "start it with the line 'morphflow: 1', then 'inputs:', 'nodes:' and 'outputs:' (see graphs/demo.yaml)";

class Parser {
 public:
  Parser(const std::filesystem::path& file, std::vector<Diagnostic>& diags) : file_(file.string()), diags_(diags) {}

  SourceLoc loc(const YAML::Node& n) const {
    auto m = n.Mark();
    if (m.line < 0) return {file_, 0, 0};
    return {file_, m.line + 1, m.column + 1};
  }
  void error(const YAML::Node& n, std::string message, std::string help = {}) {
    diags_.push_back({loc(n), std::move(message), std::move(help)});
  }
  // yaml-cpp keeps every pair of a mapping, but `map[key]` finds only the first and a loop over the pairs
  // lets the last win: a repeated key is read in one place and silently dropped in another, so it is an
  // error, reported at the second with the first's position.
  void unique_keys(const YAML::Node& map, const std::string& noun, const std::string& where, const std::string& help) {
    std::map<std::string, SourceLoc> first;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      auto [at, fresh] = first.emplace(it->first.Scalar(), loc(it->first));
      if (!fresh)
        error(it->first, "duplicate " + noun + " '" + it->first.Scalar() + "'" + (where.empty() ? "" : " in " + where) +
                             " (first at " + at->second.str() + ")",
              help);
    }
  }
  // A mapping key as text; a list or mapping used as a key (YAML's "? [a, b]") is an error, not a crash.
  std::string key_name(const YAML::Node& key) {
    if (key.IsScalar()) return key.Scalar();
    error(key, "a key must be a plain name, not a list or mapping", "write the key as a single word, e.g. sigma_mm: 2");
    return "?";
  }
  // Reports repeated keys and keys of a map that are not in `allowed` (with the nearest allowed key).
  void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed, const std::string& what) {
    unique_keys(map, "key", what, "write each key once");
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) {
        key_name(it->first);  // reports it once
        continue;
      }
      const auto& key = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      auto near = Registry::nearest(key, allowed);
      std::string all;
      for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
      error(it->first, "unknown key '" + key + "' in " + what,
            near.empty() ? "allowed keys: " + all : "did you mean '" + near + "'? allowed keys: " + all);
    }
  }
  bool is_map(const YAML::Node& n, const std::string& what) {
    if (n.IsMap()) return true;
    error(n, what + " must be a mapping", "write it as {key: value, ...} or as an indented block");
    return false;
  }
  std::string scalar(const YAML::Node& n, const std::string& what) {
    if (n.IsScalar()) return n.Scalar();
    error(n, what + " must be a single value");
    return {};
  }

  RawParam param(const std::string& name, const YAML::Node& v) {
    RawParam p;
    p.name = name;
    p.loc = loc(v);
    if (v.IsScalar()) {
      p.text = v.Scalar();
    } else if (v.IsSequence()) {
      p.text = "[";
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].IsScalar()) error(v[i], "param '" + name + "' list elements must be single values");
        else p.text += (i ? ", " : "") + v[i].Scalar();
      }
      p.text += "]";
    } else if (v.IsMap()) {
      check_keys(v, {"from", "key"}, "the binding of param '" + name + "'");
      if (!v["from"]) error(v, "the binding of param '" + name + "' has no 'from'",
                            "write {from: node.port, key: name} to take a number from an upstream scalars output");
      else p.from = scalar(v["from"], "'from'");
      p.key = v["key"] ? scalar(v["key"], "'key'") : name;
      p.bound = true;
    } else {
      error(v, "param '" + name + "' has no value");
    }
    return p;
  }
  std::vector<RawParam> params(const YAML::Node& map, const std::string& who) {
    std::vector<RawParam> out;
    if (!is_map(map, "'params'")) return out;
    unique_keys(map, "param", who, "set each param once");
    for (auto it = map.begin(); it != map.end(); ++it) {
      const auto name = key_name(it->first);
      if (!it->second.IsScalar() && !it->second.IsSequence() && !it->second.IsMap()) {
        error(it->first, "param '" + name + "' has no value", "give it a value, or remove it to use the default");
        continue;
      }
      out.push_back(param(name, it->second));
      out.back().name_loc = loc(it->first);
    }
    return out;
  }

  GraphDoc parse(const YAML::Node& root) {
    GraphDoc doc;
    if (root.IsNull()) {  // an empty file has no position of its own: point at its start
      diags_.push_back({root.Mark().line < 0 ? SourceLoc{file_, 1, 1} : loc(root), "graph file is empty", kGraphShape});
      return doc;
    }
    if (!root.IsMap()) {
      error(root, "a graph file must be a mapping with 'morphflow: 1', 'inputs', 'nodes' and 'outputs'", kGraphShape);
      return doc;
    }
    check_keys(root, {"morphflow", "doc", "inputs", "nodes", "outputs", "variants", "better"}, "the graph");
    if (!root["morphflow"]) {
      diags_.push_back({{file_, 1, 1}, "missing 'morphflow: 1' at the top of the graph", "add the line 'morphflow: 1'"});
    } else if (root["morphflow"].Scalar() != "1") {
      error(root["morphflow"], "unsupported graph format version '" + root["morphflow"].Scalar() + "'",
            "this morphflow reads 'morphflow: 1'");
    }
    if (root["doc"]) doc.doc = scalar(root["doc"], "'doc'");
    if (auto ins = root["inputs"]; ins && is_map(ins, "'inputs'")) {
      unique_keys(ins, "input name", "", "give every input its own name");
      for (auto it = ins.begin(); it != ins.end(); ++it) {
        InputDecl d;
        d.name = key_name(it->first);
        d.loc = loc(it->first);
        const YAML::Node v = it->second;  // a copy: `it->` is a proxy that dies with the statement
        if (!is_map(v, "input '" + d.name + "'")) continue;
        check_keys(v, {"type", "default", "optional", "doc", "options"}, "input '" + d.name + "'");
        if (!v["type"]) error(v, "input '" + d.name + "' has no type", "add e.g. type: image");
        else d.type = scalar(v["type"], "'type'");
        if (v["default"]) {
          d.default_path = scalar(v["default"], "'default'");
          d.path_loc = loc(v["default"]);
        }
        if (v["doc"]) d.doc = scalar(v["doc"], "'doc'");
        if (v["optional"]) {
          const std::string o = scalar(v["optional"], "'optional'");
          if (o == "true" || o == "false") d.optional = o == "true";
          else if (!o.empty()) d.optional = true, error(v["optional"], "'optional' of input '" + d.name + "' must be true or false, not '" + o + "'",
                     "write optional: true for an input a run may leave out");  // taken as meant: no second error
        }
        if (auto o = v["options"]; o && is_map(o, "'options'")) {
          unique_keys(o, "option", "input '" + d.name + "'", "set each option once");
          for (auto oit = o.begin(); oit != o.end(); ++oit)
            d.options[key_name(oit->first)] = scalar(oit->second, "option");
        }
        doc.inputs.push_back(std::move(d));
      }
    }
    if (auto ns = root["nodes"]; ns && is_map(ns, "'nodes'")) {
      unique_keys(ns, "node id", "", "give every node its own id");
      for (auto it = ns.begin(); it != ns.end(); ++it) {
        NodeDecl d;
        d.id = key_name(it->first);
        d.loc = loc(it->first);
        if (d.id.find_first_of("./ ") != std::string::npos)
          error(it->first, "node id '" + d.id + "' contains '.', '/' or a space", "use letters, digits and '_'");
        const YAML::Node v = it->second;  // a copy: `it->` is a proxy that dies with the statement
        if (!is_map(v, "node '" + d.id + "'")) continue;
        check_keys(v, {"type", "graph", "in", "params", "doc"}, "node '" + d.id + "'");
        if (v["type"]) {
          d.type = scalar(v["type"], "'type'");
          d.type_loc = loc(v["type"]);
        } else if (v["graph"]) {
          d.graph_file = scalar(v["graph"], "'graph'");
          d.type_loc = loc(v["graph"]);
        } else {
          error(v, "node '" + d.id + "' has neither 'type' nor 'graph'",
                "add 'type: domain.verb' (see `morphflow nodes`) or 'graph: file.yaml'");
        }
        if (auto in = v["in"]; in && is_map(in, "'in'")) {
          unique_keys(in, "input port", "node '" + d.id + "'", "connect each input port once");
          for (auto pit = in.begin(); pit != in.end(); ++pit)
            d.in.push_back({key_name(pit->first), scalar(pit->second, "an input source"), loc(pit->second),
                            loc(pit->first)});
        }
        if (v["params"]) d.params = params(v["params"], "node '" + d.id + "'");
        doc.nodes.push_back(std::move(d));
      }
    }
    if (auto outs = root["outputs"]; outs && is_map(outs, "'outputs'")) {
      unique_keys(outs, "output name", "", "give every output its own name");
      for (auto it = outs.begin(); it != outs.end(); ++it) {
        OutputDecl d;
        d.name = key_name(it->first);
        d.loc = loc(it->first);
        const YAML::Node v = it->second;  // a copy: `it->` is a proxy that dies with the statement
        if (v.IsScalar()) {  // short form: name: node.port
          d.from = v.Scalar();
          d.from_loc = loc(v);
        } else if (is_map(v, "output '" + d.name + "'")) {
          check_keys(v, {"from", "path", "doc"}, "output '" + d.name + "'");
          if (!v["from"]) error(v, "output '" + d.name + "' has no 'from'", "add from: node.port");
          else {
            d.from = scalar(v["from"], "'from'");
            d.from_loc = loc(v["from"]);
          }
          if (v["path"]) {
            d.path = scalar(v["path"], "'path'");
            d.path_loc = loc(v["path"]);
          }
        }
        doc.outputs.push_back(std::move(d));
      }
    }
    if (auto vs = root["variants"]; vs && is_map(vs, "'variants'")) {
      unique_keys(vs, "variant name", "", "give every variant its own name");
      for (auto it = vs.begin(); it != vs.end(); ++it) {
        VariantDecl var;
        var.name = key_name(it->first);
        var.loc = loc(it->first);
        if (var.name == "base") error(it->first, "'base' is the name of the graph as written", "pick another variant name");
        const YAML::Node v = it->second;  // a copy: `it->` is a proxy that dies with the statement
        if (!is_map(v, "variant '" + var.name + "'")) continue;
        unique_keys(v, "node", "variant '" + var.name + "'", "change each node once per variant, in one mapping");
        for (auto cit = v.begin(); cit != v.end(); ++cit) {
          NodeChange c;
          c.node = key_name(cit->first);
          c.loc = loc(cit->first);
          const YAML::Node cv = cit->second;  // a copy, as above
          if (!is_map(cv, "the change of node '" + c.node + "'")) continue;
          check_keys(cv, {"type", "params"}, "the change of node '" + c.node + "' in variant '" + var.name + "'");
          if (cv["type"]) c.type = scalar(cv["type"], "'type'");
          if (cv["params"]) c.params = params(cv["params"], "the change of node '" + c.node + "' in variant '" + var.name + "'");
          var.changes.push_back(std::move(c));
        }
        doc.variants.push_back(std::move(var));
      }
    }
    // Which way a scalar improves, so comparison tables can mark the best variant; names match a
    // column in full ("score.metrics.psnr") or by its last part ("psnr").
    if (auto b = root["better"]; b && is_map(b, "'better'")) {
      unique_keys(b, "scalar", "'better'", "say once which way each scalar improves");
      for (auto it = b.begin(); it != b.end(); ++it) {
        const auto name = key_name(it->first);
        const auto way = scalar(it->second, "'better' of '" + name + "'");
        if (way != "higher" && way != "lower")
          error(it->second, "'better' of '" + name + "' is '" + way + "'", "write higher or lower");
        else doc.better[name] = way;
      }
    }
    return doc;
  }

 private:
  std::string file_;
  std::vector<Diagnostic>& diags_;
};

}  // namespace

GraphDoc parse_graph_file(const std::filesystem::path& file, std::vector<Diagnostic>& diags) {
  Parser parser(file, diags);
  GraphDoc empty;
  empty.file = file;
  empty.unreadable = true;
  YAML::Node root;
  if (!std::filesystem::exists(file)) {
    diags.push_back({{file.string(), 0, 0}, "graph file '" + file.string() + "' does not exist", "check the path"});
    return empty;
  }
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    diags.push_back({{file.string(), e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg,
                     "check the indentation and brackets near this line"});
    return empty;
  }
  GraphDoc doc = parser.parse(root);
  doc.file = file;
  doc.unreadable = !root.IsMap();  // empty or not a mapping: reported, nothing else to check
  return doc;
}

}  // namespace mf::detail
