#include "framework/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace mf {

using nlohmann::json;

namespace {

std::string number_text(double v) { return param_text(v); }

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Escapes text for a double-quoted DOT label.
std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// The first line of a warning ("WHAT\nhelp: HOW" -> "WHAT").
std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

std::string range_text(const ParamSpec& p) {
  if (p.kind == ParamKind::Enum) {
    std::string s;
    for (const auto& c : p.choices) s += (s.empty() ? "" : "|") + c;
    return s;
  }
  if (!p.range.min && !p.range.max) return "any";
  std::string lo = p.range.min ? number_text(*p.range.min) : "-inf", hi = p.range.max ? number_text(*p.range.max) : "inf";
  return "[" + lo + ", " + hi + "]";
}

}  // namespace

std::string first_sentence(const std::string& doc) {
  int depth = 0;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const char c = doc[i];
    if (c == '(') ++depth;
    else if (c == ')' && depth > 0) --depth;
    else if (c == '.' && depth == 0 &&
             (i + 1 == doc.size() || (doc[i + 1] == ' ' && i + 2 < doc.size() && std::isupper(static_cast<unsigned char>(doc[i + 2])))))
      return doc.substr(0, i + 1);
  }
  return doc;
}

std::string report_json(const RunReport& report) {
  // Insertion order, so that scalars and params read back in the order the nodes declare them.
  using json = nlohmann::ordered_json;
  json j;
  j["graph"] = report.graph_file;
  j["variants"] = report.variants;
  j["better"] = report.better;
  j["total_seconds"] = report.total_seconds;
  j["peak_memory_bytes"] = report.peak_memory_bytes;
  j["ok"] = report.ok();
  j["cancelled"] = report.cancelled;
  j["warnings"] = report.warnings;
  j["inputs"] = json::array();
  for (const auto& in : report.inputs) j["inputs"].push_back({{"name", in.name}, {"path", in.path}, {"warnings", in.warnings}});
  j["nodes"] = json::array();
  for (const auto& n : report.nodes) {
    json e;
    e["id"] = n.id;
    e["type"] = n.type;
    e["version"] = n.version;
    e["status"] = status_name(n.status);
    e["started"] = n.started;
    e["seconds"] = n.seconds;
    e["key"] = n.key.empty() ? "" : n.key.hex();
    e["variants"] = n.variants;
    e["scalars"] = json::object();
    for (const auto& num : n.numbers) e["scalars"][num.name] = {{"value", num.value}, {"unit", num.unit}};
    e["params"] = json::object();
    for (const auto& [k, v] : n.params) e["params"][k] = v;
    e["sources"] = json::object();
    for (const auto& [port, src] : n.sources) e["sources"][port] = src;
    e["outputs"] = json::array();
    for (std::size_t k = 0; k < n.output_names.size() || k < n.outputs.size(); ++k) {
      json o{{"digest", k < n.outputs.size() ? n.outputs[k].hex() : ""}, {"summary", k < n.summaries.size() ? n.summaries[k] : ""}};
      if (k < n.output_names.size()) o["name"] = n.output_names[k], o["type"] = n.output_types[k];
      e["outputs"].push_back(o);
    }
    if (!n.error.empty()) e["error"] = n.error;
    if (!n.help.empty()) e["help"] = n.help;
    if (!n.note.empty()) e["note"] = n.note;
    e["warnings"] = n.warnings;
    e["cache_write_failed"] = n.cache_write_failed;
    j["nodes"].push_back(e);
  }
  j["outputs"] = json::array();
  for (const auto& o : report.outputs) {
    json e{{"name", o.name}, {"variant", o.variant}, {"path", o.path}, {"status", o.status}, {"warnings", o.warnings},
           {"digest", o.digest.empty() ? "" : o.digest.hex()}};
    if (!o.error.empty()) e["error"] = o.error;
    j["outputs"].push_back(e);
  }
  return j.dump(2) + "\n";
}

RunReport read_report(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read report " + path.string(), "pass the JSON written by `morphflow run --report`");
  using json = nlohmann::ordered_json;  // the file's order (report_json writes the nodes' order)
  RunReport r;
  try {
    const auto j = json::parse(in);
    r.graph_file = j.value("graph", "");
    r.variants = j.value("variants", std::vector<std::string>{"base"});
    r.better = j.value("better", std::map<std::string, std::string>{});
    r.total_seconds = j.value("total_seconds", 0.0);
    r.peak_memory_bytes = j.value("peak_memory_bytes", std::uint64_t{0});
    r.cancelled = j.value("cancelled", false);
    r.warnings = j.value("warnings", std::vector<std::string>{});
    for (const auto& i : j.value("inputs", json::array()))
      r.inputs.push_back({i.value("name", ""), i.value("path", ""), i.value("warnings", std::vector<std::string>{})});
    static const std::map<std::string, NodeStatus> kStatus{{"pending", NodeStatus::Pending}, {"ran", NodeStatus::Ran},
                                                           {"cached", NodeStatus::Cached}, {"failed", NodeStatus::Failed},
                                                           {"skipped", NodeStatus::Skipped}};
    for (const auto& e : j.at("nodes")) {
      NodeRecord n;
      n.id = e.at("id").get<std::string>();
      n.type = e.value("type", "");
      n.version = e.value("version", 0);
      n.variants = e.value("variants", std::vector<std::string>{});
      auto st = kStatus.find(e.value("status", "pending"));
      n.status = st == kStatus.end() ? NodeStatus::Pending : st->second;
      n.started = e.value("started", 0.0);
      n.seconds = e.value("seconds", 0.0);
      if (const auto key = e.value("key", ""); !key.empty()) n.key = Digest::from_hex(key);
      n.error = e.value("error", "");
      n.help = e.value("help", "");
      n.note = e.value("note", "");
      n.warnings = e.value("warnings", std::vector<std::string>{});
      const json scalars = e.value("scalars", json::object());
      for (auto it = scalars.begin(); it != scalars.end(); ++it)
        n.numbers.push_back({it.key(), it.value().at("value").is_number() ? it.value().at("value").get<double>() : std::nan(""),
                             it.value().value("unit", "")});
      const json params = e.value("params", json::object());
      for (auto it = params.begin(); it != params.end(); ++it) n.params.push_back({it.key(), it.value().get<std::string>()});
      const json sources = e.value("sources", json::object());
      for (auto it = sources.begin(); it != sources.end(); ++it) n.sources.push_back({it.key(), it.value().get<std::string>()});
      for (const auto& o : e.value("outputs", json::array())) {
        const auto d = o.value("digest", "");
        n.outputs.push_back(d.empty() ? Digest{} : Digest::from_hex(d));
        n.summaries.push_back(o.value("summary", ""));
        n.output_names.push_back(o.value("name", ""));
        n.output_types.push_back(o.value("type", ""));
      }
      r.nodes.push_back(std::move(n));
    }
    for (const auto& o : j.value("outputs", json::array())) {
      OutputRecord rec;
      rec.name = o.value("name", "");
      rec.variant = o.value("variant", "");
      rec.path = o.value("path", "");
      rec.status = o.value("status", "");
      rec.error = o.value("error", "");
      rec.warnings = o.value("warnings", std::vector<std::string>{});
      if (const auto d = o.value("digest", ""); !d.empty()) rec.digest = Digest::from_hex(d);
      r.outputs.push_back(rec);
    }
  } catch (const std::exception& e) {
    throw Error("report " + path.string() + " is not a morphflow run report: " + e.what(),
                "pass the JSON written by `morphflow run --report`");
  }
  return r;
}

std::map<std::string, std::string> read_report_statuses(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read report " + path.string(), "pass the JSON written by `morphflow run --report`");
  std::map<std::string, std::string> out;
  try {
    auto j = json::parse(in);
    for (const auto& n : j.at("nodes")) {
      const auto id = n.at("id").get<std::string>(), status = n.at("status").get<std::string>();
      out[id] = status;
      if (n.contains("variants"))
        for (const auto& v : n.at("variants")) out[id + "@" + v.get<std::string>()] = status;
    }
  } catch (const std::exception& e) {
    throw Error("report " + path.string() + " is not a morphflow run report: " + e.what());
  }
  return out;
}

std::string report_table(const RunReport& report) {
  std::size_t w_id = 4, w_type = 4;
  for (const auto& n : report.nodes) {
    w_id = std::max(w_id, n.id.size());
    w_type = std::max(w_type, n.type.size());
  }
  std::ostringstream s;
  s << std::left << std::setw(w_id + 2) << "node" << std::setw(w_type + 2) << "type" << std::setw(9) << "status"
    << std::right << std::setw(9) << "seconds" << "  scalars / notes\n";
  for (const auto& n : report.nodes) {
    s << std::left << std::setw(w_id + 2) << n.id << std::setw(w_type + 2) << n.type << std::setw(9)
      << status_name(n.status) << std::right << std::setw(9) << std::fixed << std::setprecision(3) << n.seconds << "  ";
    std::string extra;
    for (const auto& num : n.numbers) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.5g", num.value);
      extra += (extra.empty() ? "" : ", ") + num.name + "=" + buf;
    }
    if (!n.error.empty()) extra += (extra.empty() ? "" : "; ") + n.error;
    if (!n.note.empty()) extra += (extra.empty() ? "" : "; ") + n.note;
    for (const auto& w : n.warnings) extra += (extra.empty() ? "warning: " : "; warning: ") + first_line(w);
    if (extra.size() > 120) extra = extra.substr(0, 117) + "...";
    s << extra << "\n";
  }
  for (const auto& o : report.outputs)
    if (!o.path.empty() || o.status == "failed")
      s << "output " << o.name << (report.variants.size() > 1 ? " [" + o.variant + "]" : "") << ": " << o.status
        << (o.path.empty() ? "" : " " + o.path) << (o.error.empty() ? "" : " (" + o.error + ")") << "\n";
  // Everything a node's notes do not show, in full: what the readers, writers and the cache had to say.
  for (const auto& in : report.inputs)
    for (const auto& w : in.warnings) s << "warning: input " << in.name << ": " << w << "\n";
  for (const auto& o : report.outputs)
    for (const auto& w : o.warnings) s << "warning: output " << o.name << ": " << w << "\n";
  for (const auto& w : report.warnings) s << "warning: " << w << "\n";
  s << std::fixed << std::setprecision(3) << "total " << report.total_seconds << " s, peak memory "
    << format_size(report.peak_memory_bytes) << "\n";
  return s.str();
}

std::string pipeline_dot(const Pipeline& pipe, const std::map<std::string, std::string>& statuses) {
  static const std::map<std::string, std::string> kColour{
      {"ran", "palegreen"}, {"cached", "lightblue"}, {"failed", "salmon"}, {"skipped", "khaki"}};
  std::ostringstream s;
  s << "digraph morphflow {\n  rankdir=LR;\n  node [shape=box, style=\"rounded,filled\", fillcolor=white, fontname=Helvetica];\n";
  for (std::size_t k = 0; k < pipe.inputs.size(); ++k)
    s << "  in" << k << " [label=\"" << dot_escape(pipe.inputs[k].name) << "\\n(" << pipe.inputs[k].type
      << ")\", shape=ellipse, fillcolor=gray90];\n";
  for (std::size_t i = 0; i < pipe.nodes.size(); ++i) {
    const auto& n = pipe.nodes[i];
    std::string fill = "white";
    // "id@variant" first: in an ablation the same id can be several instances with different fates.
    auto it = n.variants.empty() ? statuses.end() : statuses.find(n.id + "@" + n.variants.front());
    if (it == statuses.end()) it = statuses.find(n.id);
    if (it != statuses.end())
      if (auto c = kColour.find(it->second); c != kColour.end()) fill = c->second;
    s << "  n" << i << " [label=\"" << dot_escape(n.id) << "\\n" << n.type->id;
    if (pipe.variants.size() > 1 && n.variants.size() < pipe.variants.size()) {
      s << "\\n[";
      for (std::size_t v = 0; v < n.variants.size(); ++v) s << (v ? ", " : "") << dot_escape(n.variants[v]);
      s << "]";
    }
    s << "\", fillcolor=" << fill << "];\n";
  }
  for (std::size_t i = 0; i < pipe.nodes.size(); ++i) {
    const auto& n = pipe.nodes[i];
    for (std::size_t p = 0; p < n.inputs.size(); ++p) {
      const auto& src = n.inputs[p];
      if (src.kind == Source::Kind::None) continue;
      s << "  " << (src.kind == Source::Kind::GraphInput ? "in" : "n") << src.index << " -> n" << i << " [label=\""
        << n.type->inputs[p].name << "\"];\n";
    }
    for (const auto& prm : n.params)
      if (prm.bound) s << "  n" << prm.from.index << " -> n" << i << " [style=dashed, label=\"" << prm.key << "\"];\n";
  }
  s << "}\n";
  return s.str();
}

const double* Comparison::value(const std::string& variant, const std::string& column) const {
  auto v = values.find(variant);
  if (v == values.end()) return nullptr;
  auto c = v->second.find(column);
  return c == v->second.end() ? nullptr : &c->second;
}

Comparison compare_variants(const RunReport& report) {
  Comparison c;
  c.variants = report.variants;
  std::set<std::string> seen;
  for (const auto& n : report.nodes)
    for (const auto& num : n.numbers) {
      std::string col = n.id + "." + num.name;
      if (seen.insert(col).second) c.columns.push_back(col);
      for (const auto& v : n.variants) c.values[v][col] = num.value;
    }
  for (const auto& col : c.columns) {
    const double* first = c.value(c.variants.front(), col);
    bool same = first != nullptr;
    for (const auto& v : c.variants) {
      const double* x = c.value(v, col);
      same = same && x && *x == *first;
    }
    (same ? c.constant : c.varying).push_back(col);
  }
  for (const auto& col : c.varying) {
    const auto last = col.substr(col.rfind('.') + 1);
    auto it = report.better.find(col);
    if (it == report.better.end()) it = report.better.find(last);
    if (it == report.better.end()) continue;
    c.better[col] = it->second;
    std::optional<double> best;
    for (const auto& v : c.variants)
      if (const double* x = c.value(v, col); x && !std::isnan(*x))
        if (!best || (it->second == "higher" ? *x > *best : *x < *best)) best = *x;
    if (best)
      for (const auto& v : c.variants)
        if (const double* x = c.value(v, col); x && *x == *best) c.best[col].push_back(v);
  }
  return c;
}

std::string significant(double v, int digits) {
  if (std::isfinite(v) && v == std::round(v) && std::fabs(v) < 1e9) return std::to_string(static_cast<long long>(v));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string comparison_csv(const RunReport& report) {
  if (report.variants.size() < 2) return {};
  const auto c = compare_variants(report);
  std::ostringstream s;
  s << "variant";
  for (const auto& col : c.columns) s << "," << csv_cell(col);
  s << "\n";
  for (const auto& v : c.variants) {
    s << csv_cell(v);
    for (const auto& col : c.columns) {
      s << ",";
      if (const double* x = c.value(v, col)) s << number_text(*x);
    }
    s << "\n";
  }
  return s.str();
}

std::string comparison_markdown(const RunReport& report) {
  if (report.variants.size() < 2) return {};
  const auto c = compare_variants(report);
  std::ostringstream s;
  if (!c.constant.empty()) {
    s << "Same in all " << c.variants.size() << " variants: ";
    for (std::size_t i = 0; i < c.constant.size(); ++i)
      s << (i ? ", " : "") << c.constant[i] << " = " << significant(*c.value(c.variants.front(), c.constant[i]));
    s << "\n\n";
  }
  if (c.varying.empty()) {
    s << "No scalar differs between the variants.\n";
    return s.str();
  }
  s << "| variant |";
  for (const auto& col : c.varying) s << " " << col << " |";
  s << "\n|---|";
  for (std::size_t i = 0; i < c.varying.size(); ++i) s << "---:|";
  s << "\n";
  for (const auto& v : c.variants) {
    s << "| " << v << " |";
    for (const auto& col : c.varying) {
      const double* x = c.value(v, col);
      auto b = c.best.find(col);
      const bool best = x && b != c.best.end() && std::count(b->second.begin(), b->second.end(), v);
      s << " " << (x ? (best ? "**" + significant(*x) + "**" : significant(*x)) : std::string()) << " |";
    }
    s << "\n";
  }
  if (!c.better.empty()) {
    std::vector<std::string> rules;
    for (const auto& col : c.varying)
      if (auto it = c.better.find(col); it != c.better.end()) {
        auto rule = it->second + " " + col.substr(col.rfind('.') + 1);
        if (std::find(rules.begin(), rules.end(), rule) == rules.end()) rules.push_back(rule);
      }
    s << "\n**Bold**: best per column (";
    for (std::size_t i = 0; i < rules.size(); ++i) s << (i ? ", " : "") << rules[i];
    s << " is better).\n";
  }
  return s.str();
}

std::string describe_registry(const Registry& registry) {
  std::size_t w = 0;
  for (const auto& [id, t] : registry.nodes()) w = std::max(w, id.size());
  std::ostringstream s;
  for (const auto& [id, t] : registry.nodes()) {
    s << std::left << std::setw(w + 2) << id << first_sentence(t.doc) << "\n";
  }
  return s.str();
}

std::string describe_node(const NodeType& t) {
  std::ostringstream s;
  s << t.id << " (version " << t.version << ")\n  " << t.doc << "\n";
  s << "inputs:\n";
  if (t.inputs.empty()) s << "  (none)\n";
  for (const auto& p : t.inputs)
    s << "  " << p.name << ": " << p.type << (p.required ? "" : " (optional)") << " - " << p.doc << "\n";
  s << "outputs:\n";
  for (const auto& p : t.outputs) s << "  " << p.name << ": " << p.type << " - " << p.doc << "\n";
  s << "params:\n";
  if (t.params.empty()) s << "  (none)\n";
  for (const auto& p : t.params) {
    const std::string def = param_text(p.default_value);
    s << "  " << p.name << ": " << kind_name(p.kind) << " = " << (def.empty() ? "\"\"" : def);
    if (!p.unit.empty()) s << " " << p.unit;
    s << ", range " << range_text(p) << " - " << p.doc << "\n";
  }
  return s.str();
}

std::string registry_json(const Registry& registry) {
  json j;
  j["morphflow_version"] = MORPHFLOW_VERSION;
  j["types"] = json::object();
  for (const auto& [name, t] : registry.types()) {
    json exts_r = json::array(), exts_w = json::array();
    for (const auto& r : registry.readers())
      if (r.type == name)
        for (const auto& e : r.extensions) exts_r.push_back(e);
    for (const auto& w : registry.writers())
      if (w.type == name)
        for (const auto& e : w.extensions) exts_w.push_back(e);
    j["types"][name] = {{"doc", t.doc}, {"read", exts_r}, {"write", exts_w}};
  }
  j["nodes"] = json::object();
  for (const auto& [id, t] : registry.nodes()) {
    json n{{"version", t.version}, {"doc", t.doc}, {"inputs", json::array()}, {"outputs", json::array()}, {"params", json::array()}};
    for (const auto& p : t.inputs) n["inputs"].push_back({{"name", p.name}, {"type", p.type}, {"required", p.required}, {"doc", p.doc}});
    for (const auto& p : t.outputs) n["outputs"].push_back({{"name", p.name}, {"type", p.type}, {"doc", p.doc}});
    for (const auto& p : t.params) {
      json e{{"name", p.name}, {"kind", kind_name(p.kind)}, {"default", param_text(p.default_value)}, {"unit", p.unit}, {"doc", p.doc}};
      if (p.range.min) e["min"] = *p.range.min;
      if (p.range.max) e["max"] = *p.range.max;
      if (!p.choices.empty()) e["choices"] = p.choices;
      n["params"].push_back(e);
    }
    j["nodes"][id] = n;
  }
  return j.dump(2) + "\n";
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_atomically(path, path.extension().string(), [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    out << text;
    out.close();
    if (!out) throw Error("cannot write " + path.string(), "check the folder exists and is writable");
  });
}

}  // namespace mf
