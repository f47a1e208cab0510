// Drawing for the HTML report: PNG and base64 encoding, the graph (Graphviz or a layered layout) and the
// timeline as SVG.
#include "framework/html_report.h"
#include "framework/markup.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <set>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace mf {

namespace fs = std::filesystem;

namespace {

std::uint32_t crc32(const std::string& bytes, std::uint32_t crc = 0) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (unsigned char b : bytes) crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void put_be32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put_be32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  png += body;
  put_be32(png, crc32(body));
}

const std::map<std::string, std::string>& status_fill() {
  static const std::map<std::string, std::string> k{
      {"ran", "#98fb98"}, {"cached", "#add8e6"}, {"failed", "#fa8072"}, {"skipped", "#f0e68c"}, {"pending", "#ffffff"}};
  return k;
}

std::string fill_of(NodeStatus s) {
  auto it = status_fill().find(status_name(s));
  return it == status_fill().end() ? "#ffffff" : it->second;
}

// Runs `dot -Tsvg` on the text; empty when Graphviz is not there or fails.
std::string run_dot(const std::string& dot_exe, const std::string& dot) {
  std::string exe = dot_exe;
  if (exe.find('/') == std::string::npos) {
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    exe.clear();
    for (std::string d; std::getline(dirs, d, ':');)
      if (!d.empty() && ::access((fs::path(d) / dot_exe).c_str(), X_OK) == 0) {
        exe = (fs::path(d) / dot_exe).string();
        break;
      }
  }
  if (exe.empty()) return {};
  char in_name[] = "/tmp/morphflow-dot-XXXXXX";
  const int fd = ::mkstemp(in_name);
  if (fd < 0) return {};
  ::close(fd);
  const std::string out_name = std::string(in_name) + ".svg";
  {
    std::ofstream f(in_name);
    f << dot;
  }
  std::vector<std::string> args{exe, "-Tsvg", in_name, "-o", out_name};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  std::string svg;
  if (posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ) == 0) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      std::ifstream f(out_name);
      std::stringstream s;
      s << f.rdbuf();
      svg = s.str();
    }
  }
  posix_spawn_file_actions_destroy(&actions);
  std::remove(in_name);
  std::remove(out_name.c_str());
  // Inline: drop the XML prolog and DOCTYPE, keep the <svg> element.
  const auto at = svg.find("<svg");
  return at == std::string::npos ? std::string() : svg.substr(at);
}

struct Layout {
  std::vector<std::string> names;                // inputs first, then node ids
  std::vector<std::string> labels, fills;
  std::vector<int> layer;
  std::vector<std::pair<int, int>> edges;
};

Layout layout_of(const RunReport& r) {
  Layout l;
  std::map<std::string, int> index;
  auto add = [&](const std::string& name, const std::string& label, const std::string& fill) {
    index[name] = static_cast<int>(l.names.size());
    l.names.push_back(name);
    l.labels.push_back(label);
    l.fills.push_back(fill);
    l.layer.push_back(0);
  };
  for (const auto& in : r.inputs) add("input:" + in.name, in.name, "#e5e5e5");
  for (const auto& n : r.nodes) {
    std::string name = n.id;
    if (index.count(name)) name += "@" + (n.variants.empty() ? std::string() : n.variants.front());
    std::string label = n.id + "\n" + n.type;
    if (r.variants.size() > 1 && n.variants.size() < r.variants.size()) {
      label += "\n[";
      for (std::size_t k = 0; k < n.variants.size(); ++k) label += (k ? ", " : "") + n.variants[k];
      label += "]";
    }
    add(name, label, fill_of(n.status));
  }
  // Sources name "node.port" or a graph input; in an ablation a source id resolves to the instance of
  // the same variant, which the report lists before its consumers.
  for (std::size_t i = 0; i < r.nodes.size(); ++i) {
    const int to = static_cast<int>(r.inputs.size() + i);
    for (const auto& [port, src] : r.nodes[i].sources) {
      int from = -1;
      if (auto it = index.find("input:" + src); it != index.end()) from = it->second;
      else {
        const auto id = src.substr(0, src.rfind('.'));
        for (std::size_t k = 0; k < i; ++k)
          if (r.nodes[k].id == id) {
            const auto& va = r.nodes[k].variants;
            const auto& vb = r.nodes[i].variants;
            const bool shared = va.empty() || vb.empty() ||
                                std::any_of(vb.begin(), vb.end(), [&](const std::string& v) { return std::count(va.begin(), va.end(), v); });
            if (shared) from = static_cast<int>(r.inputs.size() + k);
          }
      }
      if (from < 0) continue;
      l.edges.push_back({from, to});
      l.layer[to] = std::max(l.layer[to], l.layer[from] + 1);
    }
  }
  return l;
}

// A plain layered drawing: columns by longest path from the inputs, boxes stacked in each column.
std::string layered_svg(const RunReport& r) {
  const Layout l = layout_of(r);
  const int bw = 150, bh = 40, gx = 60, gy = 16;
  std::map<int, int> count;
  std::vector<std::pair<int, int>> pos(l.names.size());
  int max_layer = 0, max_rows = 0;
  for (std::size_t i = 0; i < l.names.size(); ++i) {
    pos[i] = {l.layer[i], count[l.layer[i]]++};
    max_layer = std::max(max_layer, l.layer[i]);
    max_rows = std::max(max_rows, count[l.layer[i]]);
  }
  const int width = (max_layer + 1) * (bw + gx) + 10, height = max_rows * (bh + gy) + 10;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"graph\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"Helvetica,Arial,sans-serif\" font-size=\"11\">\n"
    << "<defs><marker id=\"arrow\" markerWidth=\"8\" markerHeight=\"8\" refX=\"8\" refY=\"4\" orient=\"auto\">"
       "<path d=\"M0,0 L8,4 L0,8 z\" fill=\"#555\"/></marker></defs>\n";
  auto x_of = [&](int i) { return 5 + pos[i].first * (bw + gx); };
  auto y_of = [&](int i) { return 5 + pos[i].second * (bh + gy); };
  for (const auto& [a, b] : l.edges)
    s << "<path d=\"M" << x_of(a) + bw << "," << y_of(a) + bh / 2 << " C" << x_of(a) + bw + gx / 2 << "," << y_of(a) + bh / 2
      << " " << x_of(b) - gx / 2 << "," << y_of(b) + bh / 2 << " " << x_of(b) << "," << y_of(b) + bh / 2
      << "\" fill=\"none\" stroke=\"#555\" marker-end=\"url(#arrow)\"/>\n";
  for (std::size_t i = 0; i < l.names.size(); ++i) {
    const auto nl = l.labels[i].find('\n');
    s << "<g><rect x=\"" << x_of(i) << "\" y=\"" << y_of(i) << "\" width=\"" << bw << "\" height=\"" << bh
      << "\" rx=\"6\" fill=\"" << l.fills[i] << "\" stroke=\"#333\"/>"
      << "<text x=\"" << x_of(i) + bw / 2 << "\" y=\"" << y_of(i) + (nl == std::string::npos ? 24 : 17)
      << "\" text-anchor=\"middle\" font-weight=\"bold\">" << escape_markup(l.labels[i].substr(0, nl)) << "</text>";
    if (nl != std::string::npos) {
      std::string rest = l.labels[i].substr(nl + 1);
      std::replace(rest.begin(), rest.end(), '\n', ' ');
      s << "<text x=\"" << x_of(i) + bw / 2 << "\" y=\"" << y_of(i) + 32 << "\" text-anchor=\"middle\">" << escape_markup(rest) << "</text>";
    }
    s << "</g>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace

std::string png_bytes(int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, no interlace
  chunk(png, "IHDR", ihdr);
  // Scanlines with filter byte 0, in zlib's stored (uncompressed) deflate blocks, Adler-32 at the end.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(height) * (3 * width + 1));
  for (int y = 0; y < height; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(rgb.data()) + static_cast<std::size_t>(y) * 3 * width, 3 * static_cast<std::size_t>(width));
  }
  std::string z("\x78\x01", 2);
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  for (std::size_t at = 0; at < raw.size() || at == 0;) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    const bool last = at + n >= raw.size();
    z += static_cast<char>(last ? 1 : 0);
    z += static_cast<char>(n & 0xFF);
    z += static_cast<char>(n >> 8);
    z += static_cast<char>(~n & 0xFF);
    z += static_cast<char>((~n >> 8) & 0xFF);
    z.append(raw, at, n);
    at += n;
    if (last) break;
  }
  put_be32(z, (b << 16) | a);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  return png;
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

std::string report_dot(const RunReport& r) {
  const Layout l = layout_of(r);
  std::ostringstream s;
  s << "digraph morphflow {\n  rankdir=LR;\n  node [shape=box, style=\"rounded,filled\", fontname=Helvetica, fontsize=11];\n";
  for (std::size_t i = 0; i < l.names.size(); ++i) {
    std::string label;
    for (char c : l.labels[i]) label += c == '\n' ? std::string("\\n") : c == '"' ? std::string("\\\"") : std::string(1, c);
    s << "  n" << i << " [label=\"" << label << "\", fillcolor=\"" << l.fills[i] << "\""
      << (l.names[i].rfind("input:", 0) == 0 ? ", shape=ellipse" : "") << "];\n";
  }
  for (const auto& [a, b] : l.edges) s << "  n" << a << " -> n" << b << ";\n";
  s << "}\n";
  return s.str();
}

std::string graph_svg(const RunReport& r, const std::string& dot_exe) {
  if (!dot_exe.empty())
    if (auto svg = run_dot(dot_exe, report_dot(r)); !svg.empty()) return svg;
  return layered_svg(r);
}

std::string timeline_svg(const RunReport& r) {
  std::vector<const NodeRecord*> rows;
  for (const auto& n : r.nodes)
    if (n.status != NodeStatus::Pending) rows.push_back(&n);
  std::stable_sort(rows.begin(), rows.end(), [](const NodeRecord* a, const NodeRecord* b) { return a->started < b->started; });
  double end = r.total_seconds;
  for (const auto* n : rows) end = std::max(end, n->started + n->seconds);
  if (end <= 0) end = 1;
  const int label_w = 300, plot_w = 560, row_h = 18, top = 22;
  const int height = top + static_cast<int>(rows.size()) * row_h + 8;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"timeline\" width=\"" << label_w + plot_w + 70 << "\" height=\"" << height
    << "\" font-family=\"Helvetica,Arial,sans-serif\" font-size=\"11\">\n"
    << "<defs><pattern id=\"hit\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" patternTransform=\"rotate(45)\">"
       "<rect width=\"6\" height=\"6\" fill=\"#add8e6\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#4682b4\" stroke-width=\"2\"/>"
       "</pattern></defs>\n";
  for (int t = 0; t <= 4; ++t) {
    const double x = label_w + plot_w * t / 4.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g s", end * t / 4.0);
    s << "<line x1=\"" << x << "\" y1=\"" << top - 4 << "\" x2=\"" << x << "\" y2=\"" << height - 4
      << "\" stroke=\"#ddd\"/><text x=\"" << x << "\" y=\"12\" text-anchor=\"middle\">" << buf << "</text>\n";
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& n = *rows[k];
    const double x = label_w + plot_w * n.started / end, w = std::max(2.0, plot_w * n.seconds / end);
    const int y = top + static_cast<int>(k) * row_h;
    const std::string fill = n.status == NodeStatus::Cached ? "url(#hit)" : fill_of(n.status);
    // In an ablation one id is several instances: name the variant of those that are not shared by all.
    const std::string label = n.id + (r.variants.size() > 1 && n.variants.size() == 1 ? " [" + n.variants.front() + "]" : "");
    char secs[32];
    std::snprintf(secs, sizeof secs, "%.3f s", n.seconds);
    s << "<g class=\"bar " << status_name(n.status) << "\"><title>" << escape_markup(n.id) << " (" << escape_markup(n.type) << "): "
      << status_name(n.status) << ", start " << n.started << " s, " << secs << "</title>"
      << "<text x=\"" << label_w - 6 << "\" y=\"" << y + 12 << "\" text-anchor=\"end\">" << escape_markup(label) << "</text>"
      << "<rect x=\"" << x << "\" y=\"" << y + 2 << "\" width=\"" << w << "\" height=\"" << row_h - 5 << "\" fill=\"" << fill
      << "\" stroke=\"#333\" stroke-width=\"0.5\"/>"
      << "<text x=\"" << x + w + 4 << "\" y=\"" << y + 12 << "\" fill=\"#555\">"
      << (n.status == NodeStatus::Cached ? "cached" : n.status == NodeStatus::Ran ? secs : status_name(n.status)) << "</text></g>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace mf
