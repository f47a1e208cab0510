// The HTML report of a run and of a cohort: sections of tables, SVG drawings and inline pictures.
#include "framework/html_report.h"
#include "framework/markup.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "framework/report.h"

namespace mf {

namespace fs = std::filesystem;

namespace {

const char* kStyle = R"(<style>
body{font-family:Helvetica,Arial,sans-serif;margin:24px;color:#222;max-width:1400px}
h1{font-size:20px;margin-bottom:4px} h2{font-size:16px;border-bottom:1px solid #ccc;padding-bottom:2px;margin-top:28px}
table{border-collapse:collapse;font-size:12px;margin:6px 0} th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f2f2f2} td.l,th.l{text-align:left} .best{font-weight:bold;background:#e6ffe6}
.status{display:inline-block;padding:0 6px;border-radius:3px} .ran{background:#98fb98} .cached{background:#add8e6}
.failed{background:#fa8072} .skipped{background:#f0e68c} .pending{background:#fff}
details{margin:4px 0;border:1px solid #ddd;border-radius:4px;padding:2px 8px} summary{cursor:pointer}
figure{display:inline-block;margin:4px 8px 4px 0;text-align:center;font-size:11px} .error{color:#a00;white-space:pre-wrap}
.muted{color:#777} .plots svg{margin:0 8px 8px 0;border:1px solid #eee}
.graph svg{max-width:100%;height:auto} .wide{overflow-x:auto}
</style>
)";

std::string fmt(double v) { return significant(v); }

std::string status_span(const std::string& status) {
  return "<span class=\"status " + status + "\">" + status + "</span>";
}

std::string picture_html(const Picture& p, int max_side, bool caption = true) {
  const double shown_h = p.height * p.aspect;
  const double scale = max_side / std::max<double>(p.width, shown_h);
  const int w = std::max(1, static_cast<int>(std::lround(p.width * scale))), h = std::max(1, static_cast<int>(std::lround(shown_h * scale)));
  std::ostringstream s;
  s << "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << p.width
    << " " << p.height << "\" preserveAspectRatio=\"none\"><image width=\"" << p.width << "\" height=\"" << p.height
    << "\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64," << base64(png_bytes(p.width, p.height, p.rgb)) << "\"/>";
  for (const auto& line : p.lines) {
    s << "<polyline fill=\"none\" stroke=\"#ffd700\" stroke-width=\"" << std::max(0.4, 1.2 / scale) << "\" points=\"";
    for (const auto& [x, y] : line) s << x << "," << y << " ";
    s << "\"/>";
  }
  s << "</svg>";
  if (caption) s << "<figcaption>" << escape_markup(p.caption) << "</figcaption>";
  else s << "<title>" << escape_markup(p.caption) << "</title>";
  s << "</figure>";
  return s.str();
}

// A node output's value from the cache, or nothing (no cache given, entry collected, type unknown).
ValuePtr cached_value(const NodeRecord& n, std::size_t port, const HtmlOptions& o) {
  if (!o.cache || !o.registry || n.key.empty() || (n.status != NodeStatus::Ran && n.status != NodeStatus::Cached)) return nullptr;
  try {
    auto e = o.cache->lookup(n.key);
    if (!e || port >= e->outputs.size()) return nullptr;
    return o.cache->load(*o.registry, *e, port);
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::vector<Picture> pictures_of(const NodeRecord& n, std::size_t port, const HtmlOptions& o) {
  if (!o.previews || port >= n.output_types.size()) return {};
  auto it = o.previews->by_type.find(n.output_types[port]);
  if (it == o.previews->by_type.end()) return {};
  auto v = cached_value(n, port, o);
  if (!v) return {};
  try {
    return it->second(*v);
  } catch (const std::exception&) {
    return {};
  }
}

std::string comparison_html(const RunReport& r) {
  const auto c = compare_variants(r);
  std::ostringstream s;
  s << "<h2>Variants</h2>\n";
  if (!c.constant.empty()) {
    s << "<p class=\"muted\">Same in all " << c.variants.size() << " variants: ";
    for (std::size_t i = 0; i < c.constant.size(); ++i)
      s << (i ? ", " : "") << escape_markup(c.constant[i]) << " = " << fmt(*c.value(c.variants.front(), c.constant[i]));
    s << "</p>\n";
  }
  if (c.varying.empty()) return s.str() + "<p>No scalar differs between the variants.</p>\n";
  s << "<div class=\"wide\"><table class=\"comparison\"><tr><th class=\"l\">variant</th>";
  for (const auto& col : c.varying) {
    auto b = c.better.find(col);
    s << "<th>" << escape_markup(col) << (b == c.better.end() ? "" : b->second == "higher" ? " &uarr;" : " &darr;") << "</th>";
  }
  s << "</tr>\n";
  for (const auto& v : c.variants) {
    s << "<tr><td class=\"l\">" << escape_markup(v) << "</td>";
    for (const auto& col : c.varying) {
      const double* x = c.value(v, col);
      auto b = c.best.find(col);
      const bool best = x && b != c.best.end() && std::count(b->second.begin(), b->second.end(), v);
      s << "<td" << (best ? " class=\"best\"" : "") << ">" << (x ? fmt(*x) : "") << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</table></div>\n<p class=\"muted\">&uarr;/&darr;: higher/lower is better (the graph's <code>better:</code>); best in bold.</p>\n";
  // A one-parameter sweep ("node.param=value" variants): each differing scalar against the param.
  std::string key;
  std::vector<double> xs;
  for (const auto& v : c.variants) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || v.find(',') != std::string::npos || (!key.empty() && v.substr(0, eq) != key)) {
      xs.clear();
      break;
    }
    key = v.substr(0, eq);
    try {
      std::size_t used = 0;
      xs.push_back(std::stod(v.substr(eq + 1), &used));
      if (used != v.size() - eq - 1) throw std::invalid_argument("");
    } catch (const std::exception&) {
      xs.clear();
      break;
    }
  }
  if (xs.size() >= 2) {
    s << "<div class=\"plots\">\n";
    const double x0 = *std::min_element(xs.begin(), xs.end()), x1 = *std::max_element(xs.begin(), xs.end());
    for (const auto& col : c.varying) {
      std::vector<std::pair<double, double>> pts;
      for (std::size_t k = 0; k < xs.size(); ++k)
        if (const double* y = c.value(c.variants[k], col); y && std::isfinite(*y)) pts.push_back({xs[k], *y});
      if (pts.size() < 2) continue;
      std::sort(pts.begin(), pts.end());
      double y0 = pts[0].second, y1 = y0;
      for (const auto& p : pts) y0 = std::min(y0, p.second), y1 = std::max(y1, p.second);
      if (y1 == y0) y1 = y0 + 1;
      const double W = 250, H = 150, L = 58, B = 28, T = 18;
      auto px = [&](double x) { return L + (x1 == x0 ? 0.5 : (x - x0) / (x1 - x0)) * (W - L - 10); };
      auto py = [&](double y) { return T + (1 - (y - y0) / (y1 - y0)) * (H - T - B); };
      s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"sweep\" width=\"" << W << "\" height=\"" << H
        << "\" font-family=\"Helvetica,Arial,sans-serif\" font-size=\"10\"><text x=\"" << W / 2 << "\" y=\"12\" text-anchor=\"middle\">"
        << escape_markup(col) << "</text><polyline fill=\"none\" stroke=\"#4682b4\" stroke-width=\"1.5\" points=\"";
      for (const auto& p : pts) s << px(p.first) << "," << py(p.second) << " ";
      s << "\"/>";
      for (const auto& p : pts) s << "<circle cx=\"" << px(p.first) << "\" cy=\"" << py(p.second) << "\" r=\"2.5\" fill=\"#4682b4\"/>";
      s << "<text x=\"" << L - 4 << "\" y=\"" << py(y1) + 4 << "\" text-anchor=\"end\">" << fmt(y1) << "</text>"
        << "<text x=\"" << L - 4 << "\" y=\"" << py(y0) << "\" text-anchor=\"end\">" << fmt(y0) << "</text>"
        << "<text x=\"" << px(x0) << "\" y=\"" << H - 14 << "\" text-anchor=\"middle\">" << fmt(x0) << "</text>"
        << "<text x=\"" << px(x1) << "\" y=\"" << H - 14 << "\" text-anchor=\"middle\">" << fmt(x1) << "</text>"
        << "<text x=\"" << (L + W) / 2 << "\" y=\"" << H - 3 << "\" text-anchor=\"middle\">" << escape_markup(key) << "</text></svg>\n";
    }
    s << "</div>\n";
  }
  return s.str();
}

// Tables with the same header (e.g. the Jacobian-ratio bins of a patient mesh and of its atlas) drawn as
// one grouped bar chart of their last numeric column, beside their values.
std::string tables_html(const RunReport& r, const HtmlOptions& o) {
  struct Found {
    std::string label;
    std::vector<std::vector<std::string>> rows;
  };
  std::map<std::vector<std::string>, std::vector<Found>> groups;
  for (const auto& n : r.nodes)
    for (std::size_t p = 0; p < n.output_types.size(); ++p) {
      if (n.output_types[p] != "table") continue;
      auto v = cached_value(n, p, o);
      if (!v) continue;
      auto rows = v->rows();
      if (rows.size() < 2) continue;
      groups[rows.front()].push_back({n.id + "." + n.output_names[p] +
                                          (r.variants.size() > 1 && n.variants.size() == 1 ? " [" + n.variants.front() + "]" : ""),
                                      rows});
    }
  if (groups.empty()) return {};
  static const char* kColours[] = {"#4682b4", "#e9967a", "#8fbc8f", "#9370db", "#daa520", "#708090"};
  std::ostringstream s;
  s << "<h2>Tables</h2>\n";
  for (const auto& [header, found] : groups) {
    const std::size_t value_col = header.size() - 1;
    const std::size_t nrows = found.front().rows.size() - 1;
    double vmax = 0;
    bool numeric = true;
    for (const auto& f : found)
      for (std::size_t k = 1; k < f.rows.size(); ++k) try {
          vmax = std::max(vmax, std::stod(f.rows[k].at(value_col)));
        } catch (const std::exception&) {
          numeric = false;
        }
    if (numeric && vmax > 0) {
      const double W = 60.0 + nrows * (found.size() * 16 + 14), H = 190, B = 34, T = 20;
      s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"histogram\" width=\"" << W << "\" height=\"" << H
        << "\" font-family=\"Helvetica,Arial,sans-serif\" font-size=\"10\"><text x=\"40\" y=\"12\">" << escape_markup(header[value_col])
        << " by " << escape_markup(header[0]) << "</text>";
      for (std::size_t k = 0; k < nrows; ++k) {
        const double gx = 44 + k * (found.size() * 16 + 14);
        for (std::size_t f = 0; f < found.size(); ++f) {
          double v = 0;
          try {
            v = std::stod(found[f].rows.at(k + 1).at(value_col));
          } catch (const std::exception&) {
          }
          const double h = (H - T - B) * v / vmax;
          s << "<rect x=\"" << gx + f * 16 << "\" y=\"" << H - B - h << "\" width=\"14\" height=\"" << h << "\" fill=\""
            << kColours[f % 6] << "\"><title>" << escape_markup(found[f].label) << ": " << v << "</title></rect>";
        }
        s << "<text x=\"" << gx + found.size() * 8 << "\" y=\"" << H - B + 12 << "\" text-anchor=\"middle\">"
          << escape_markup(found.front().rows.at(k + 1).at(0)) << "</text>";
      }
      for (std::size_t f = 0; f < found.size(); ++f)
        s << "<rect x=\"" << 44 + f * 150 << "\" y=\"" << H - 12 << "\" width=\"10\" height=\"10\" fill=\"" << kColours[f % 6]
          << "\"/><text x=\"" << 58 + f * 150 << "\" y=\"" << H - 3 << "\">" << escape_markup(found[f].label) << "</text>";
      s << "</svg>\n";
    }
    s << "<table><tr>";
    for (const auto& h : header) s << "<th>" << escape_markup(h) << "</th>";
    s << "<th class=\"l\">from</th></tr>\n";
    for (const auto& f : found)
      for (std::size_t k = 1; k < f.rows.size(); ++k) {
        s << "<tr>";
        for (const auto& cell : f.rows[k]) s << "<td>" << escape_markup(cell) << "</td>";
        s << "<td class=\"l\">" << escape_markup(f.label) << "</td></tr>\n";
      }
    s << "</table>\n";
  }
  return s.str();
}

std::string node_html(const NodeRecord& n, const RunReport& r, const HtmlOptions& o) {
  std::ostringstream s;
  const std::string status = status_name(n.status);
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.3f s", n.seconds);
  s << "<details class=\"node\"" << (n.status == NodeStatus::Failed ? " open" : "") << "><summary><b>" << escape_markup(n.id) << "</b> ("
    << escape_markup(n.type) << " v" << n.version << ") " << status_span(status) << " " << secs;
  if (r.variants.size() > 1 && n.variants.size() < r.variants.size()) {
    s << " <span class=\"muted\">[";
    for (std::size_t k = 0; k < n.variants.size(); ++k) s << (k ? ", " : "") << escape_markup(n.variants[k]);
    s << "]</span>";
  }
  s << "</summary>\n";
  if (!n.error.empty()) s << "<p class=\"error\">error: " << escape_markup(n.error) << (n.help.empty() ? "" : "\nhelp: " + escape_markup(n.help)) << "</p>\n";
  if (!n.note.empty()) s << "<p class=\"muted\">" << escape_markup(n.note) << "</p>\n";
  for (const auto& w : n.warnings) s << "<p class=\"error\">warning: " << escape_markup(w) << "</p>\n";
  if (!n.params.empty()) {
    s << "<table class=\"params\"><tr><th class=\"l\">param</th><th class=\"l\">value</th></tr>";
    for (const auto& [k, v] : n.params) s << "<tr><td class=\"l\">" << escape_markup(k) << "</td><td class=\"l\">" << escape_markup(v) << "</td></tr>";
    s << "</table>\n";
  }
  if (!n.numbers.empty()) {
    s << "<table class=\"scalars\"><tr><th class=\"l\">scalar</th><th>value</th><th class=\"l\">unit</th></tr>";
    for (const auto& num : n.numbers)
      s << "<tr><td class=\"l\">" << escape_markup(num.name) << "</td><td>" << fmt(num.value) << "</td><td class=\"l\">" << escape_markup(num.unit)
        << "</td></tr>";
    s << "</table>\n";
  }
  for (std::size_t p = 0; p < n.summaries.size(); ++p) {
    s << "<p class=\"muted\">" << escape_markup(p < n.output_names.size() ? n.output_names[p] : "output " + std::to_string(p)) << ": "
      << escape_markup(n.summaries[p]) << "</p>\n";
    for (const auto& pic : pictures_of(n, p, o)) s << picture_html(pic, 220);
  }
  s << "</details>\n";
  return s.str();
}

// A mesh output drawn over the image output nearest before it in the report (e.g. the patient image a
// warped mesh was registered to), when a previewer knows the pair.
std::string overlays_html(const RunReport& r, const HtmlOptions& o) {
  if (!o.previews || o.previews->overlays.empty()) return {};
  std::ostringstream s;
  for (std::size_t i = 0; i < r.nodes.size(); ++i)
    for (std::size_t p = 0; p < r.nodes[i].output_types.size(); ++p)
      for (const auto& [types, draw] : o.previews->overlays) {
        if (r.nodes[i].output_types[p] != types.second) continue;
        // The base: the last output of the base type listed before this node (else after it).
        const NodeRecord* base = nullptr;
        std::size_t base_port = 0;
        for (std::size_t k = 0; k < r.nodes.size(); ++k)
          for (std::size_t q = 0; q < r.nodes[k].output_types.size(); ++q)
            if (r.nodes[k].output_types[q] == types.first && (k < i || !base)) base = &r.nodes[k], base_port = q;
        if (!base) continue;
        auto under = cached_value(*base, base_port, o);
        auto over = cached_value(r.nodes[i], p, o);
        if (!under || !over) continue;
        std::vector<Picture> pics;
        try {
          pics = draw(*under, *over);
        } catch (const std::exception&) {
          continue;
        }
        if (pics.empty()) continue;
        s << "<p>" << escape_markup(r.nodes[i].id + "." + r.nodes[i].output_names[p]) << " over "
          << escape_markup(base->id + "." + base->output_names[base_port]) << "</p>\n";
        for (const auto& pic : pics) s << picture_html(pic, 300);
      }
  const auto body = s.str();
  return body.empty() ? std::string() : "<h2>Meshes over images</h2>\n" + body;
}

// Pictures of the graph's outputs (the values people look at first), found by digest among the nodes.
std::string output_pictures_html(const RunReport& r, const HtmlOptions& o) {
  std::ostringstream s;
  std::set<std::string> drawn;
  for (const auto& out : r.outputs) {
    if (out.digest.empty() || !drawn.insert(out.digest.hex()).second) continue;
    for (const auto& n : r.nodes)
      for (std::size_t p = 0; p < n.outputs.size(); ++p)
        if (n.outputs[p] == out.digest) {
          const auto pics = pictures_of(n, p, o);
          if (pics.empty()) continue;
          s << "<div class=\"output\"><p><b>" << escape_markup(out.name) << "</b>" << (r.variants.size() > 1 ? " [" + escape_markup(out.variant) + "]" : "")
            << " <span class=\"muted\">" << escape_markup(n.id + "." + (p < n.output_names.size() ? n.output_names[p] : "")) << ": "
            << escape_markup(p < n.summaries.size() ? n.summaries[p] : "") << "</span></p>";
          for (const auto& pic : pics) s << picture_html(pic, 240);
          s << "</div>\n";
          p = n.outputs.size();
        }
  }
  const auto body = s.str();
  return body.empty() ? std::string() : "<h2>Output images</h2>\n" + body;
}

}  // namespace

std::string report_html(const RunReport& r, const HtmlOptions& o) {
  std::map<std::string, int> counts;
  for (const auto& n : r.nodes) ++counts[status_name(n.status)];
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>morphflow: " << escape_markup(fs::path(r.graph_file).filename().string())
    << "</title>\n" << kStyle << "</head><body>\n"
    << "<h1>" << escape_markup(fs::path(r.graph_file).filename().string()) << " " << status_span(r.ok() ? "ran" : "failed") << "</h1>\n"
    << "<p class=\"muted\">" << escape_markup(r.graph_file) << "<br>";
  char total[64];
  std::snprintf(total, sizeof total, "%.3f s", r.total_seconds);
  s << r.nodes.size() << " nodes (";
  bool first = true;
  for (const auto& [k, v] : counts) s << (first ? "" : ", ") << v << " " << k, first = false;
  s << "), total " << total << ", peak memory " << format_size(r.peak_memory_bytes);
  if (r.variants.size() > 1) s << ", " << r.variants.size() << " variants";
  s << "</p>\n";
  s << "<h2>Graph</h2>\n<div class=\"graph\">" << graph_svg(r, o.dot_exe) << "</div>\n";
  s << "<h2>Timeline</h2>\n<div>" << timeline_svg(r) << "</div>\n"
    << "<p class=\"muted\">bars from each node's start to its end; hatched: a cache hit</p>\n";
  s << output_pictures_html(r, o);
  if (r.variants.size() > 1) s << comparison_html(r);
  s << tables_html(r, o) << overlays_html(r, o);
  s << "<h2>Nodes</h2>\n";
  for (const auto& n : r.nodes) s << node_html(n, r, o);
  if (!r.outputs.empty()) {
    s << "<h2>Outputs</h2>\n<table><tr><th class=\"l\">output</th><th class=\"l\">variant</th><th class=\"l\">status</th><th class=\"l\">path</th></tr>\n";
    for (const auto& out : r.outputs)
      s << "<tr><td class=\"l\">" << escape_markup(out.name) << "</td><td class=\"l\">" << escape_markup(out.variant) << "</td><td class=\"l\">"
        << escape_markup(out.status) << "</td><td class=\"l\">" << escape_markup(out.path) << (out.error.empty() ? "" : " (" + escape_markup(out.error) + ")")
        << "</td></tr>\n";
    s << "</table>\n";
  }
  if (!r.warnings.empty()) {
    s << "<h2>Warnings</h2>\n";
    for (const auto& w : r.warnings) s << "<p class=\"error\">" << escape_markup(w) << "</p>\n";
  }
  s << "</body></html>\n";
  return s.str();
}

std::string cohort_html(const Cohort& cohort, const CohortTable& t, const HtmlOptions& o) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>morphflow cohort: " << escape_markup(cohort.dir.filename().string())
    << "</title>\n" << kStyle << "</head><body>\n<h1>Cohort " << escape_markup(cohort.dir.string()) << "</h1>\n<p class=\"muted\">graph "
    << escape_markup(cohort.graph.string()) << "<br>manifest " << escape_markup(cohort.manifest.string()) << "<br>" << t.ids.size()
    << " subjects done, " << t.failures.size() << " not</p>\n<h2>Subjects</h2>\n<div class=\"wide\"><table class=\"cohort\"><tr><th class=\"l\">id</th><th>picture</th>";
  for (const auto& c : t.columns) s << "<th>" << escape_markup(c) << "</th>";
  s << "</tr>\n";
  for (const auto& id : t.ids) {
    s << "<tr class=\"subject\"><td class=\"l\">";
    const fs::path page = cohort.dir / id / "report.html";
    if (fs::exists(page)) s << "<a href=\"" << escape_markup(id) << "/report.html\">" << escape_markup(id) << "</a>";
    else s << escape_markup(id);
    s << "</td><td>";
    // The thumbnail: the first picture of the first graph output that has one (else of any node output).
    try {
      const RunReport r = read_report(cohort.dir / id / "report.json");
      std::vector<std::pair<const NodeRecord*, std::size_t>> candidates;
      for (const auto& out : r.outputs)
        for (const auto& n : r.nodes)
          for (std::size_t p = 0; p < n.outputs.size(); ++p)
            if (!out.digest.empty() && n.outputs[p] == out.digest) candidates.push_back({&n, p});
      for (const auto& n : r.nodes)
        for (std::size_t p = 0; p < n.output_types.size(); ++p) candidates.push_back({&n, p});
      for (const auto& [n, p] : candidates)
        if (auto pics = pictures_of(*n, p, o); !pics.empty()) {
          s << picture_html(pics.front(), 96, false);
          break;
        }
    } catch (const std::exception&) {
    }
    s << "</td>";
    for (const auto& c : t.columns) {
      auto it = t.values.at(id).find(c);
      s << "<td>" << (it == t.values.at(id).end() ? "" : fmt(it->second)) << "</td>";
    }
    s << "</tr>\n";
  }
  // The statistics rows, as cohort.md has them.
  const auto summary = cohort_summary_csv(t);
  std::istringstream lines(summary);
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (cells.empty() || cells[0] == "n") continue;
    s << "<tr class=\"stat\"><th class=\"l\">" << cells[0] << "</th><td></td>";
    for (std::size_t k = 1; k <= t.columns.size(); ++k) {
      std::string v = k < cells.size() ? cells[k] : "";
      try {
        if (!v.empty()) v = fmt(std::stod(v));
      } catch (const std::exception&) {
      }
      s << "<td>" << v << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</table></div>\n";
  // When each subject ran (its task's start and length; several hosts' clocks are taken as they are).
  RunReport runs;
  double first = 0;
  for (const auto& st : cohort_status(cohort))
    if (st.state == SubjectState::Done || st.state == SubjectState::Failed)
      if (st.started > 0 && (first == 0 || st.started < first)) first = st.started;
  for (const auto& st : cohort_status(cohort)) {
    if ((st.state != SubjectState::Done && st.state != SubjectState::Failed) || st.started <= 0) continue;
    NodeRecord n;
    n.id = st.id;
    n.type = "subject";
    n.status = st.state == SubjectState::Done ? NodeStatus::Ran : NodeStatus::Failed;
    n.started = st.started - first;
    n.seconds = st.seconds;
    runs.total_seconds = std::max(runs.total_seconds, n.started + n.seconds);
    runs.nodes.push_back(n);
  }
  if (!runs.nodes.empty()) s << "<h2>Timeline</h2>\n<div>" << timeline_svg(runs) << "</div>\n";
  if (!t.failures.empty()) {
    s << "<h2>Not done</h2>\n<ul>\n";
    for (const auto& f : t.failures) {
      s << "<li class=\"failure\"><b>" << escape_markup(f.id) << "</b>: " << status_span(subject_state_name(f.state) == std::string("failed") ? "failed" : "pending")
        << " " << escape_markup(subject_state_name(f.state));
      if (!f.failed_node.empty()) s << " at node '" << escape_markup(f.failed_node) << "' (" << escape_markup(f.failed_type) << ")";
      if (!f.error.empty()) s << ": " << escape_markup(f.error.substr(0, f.error.find('\n')));
      if (f.state == SubjectState::Failed) s << " <span class=\"muted\">log: " << escape_markup(f.log.string()) << "</span>";
      s << "</li>\n";
    }
    s << "</ul>\n";
  }
  s << "</body></html>\n";
  return s.str();
}

}  // namespace mf
