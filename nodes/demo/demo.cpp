#include "nodes/demo/demo.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "framework/cache.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/demo/demo_graph.h"
#include "nodes/types/scalars.h"

namespace mf {

namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& path, const char* text) {
  write_atomically(path, ".yaml", [&](const fs::path& tmp) {
    std::ofstream out(tmp);
    out << text;
  });
}

const NodeRecord* find_node(const RunReport& report, const std::string& id) {
  for (const auto& n : report.nodes)
    if (n.id == id) return &n;
  return nullptr;
}

std::string number(const NodeRecord* n, const std::string& name, int precision = 3) {
  if (n)
    for (const auto& v : n->numbers)
      if (v.name == name) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.*f", precision, v.value);
        return buf;
      }
  return "?";
}

// The jr_table output of a mesh.quality node, from the cache entry its run stored (null when absent).
std::shared_ptr<const Table> jr_table(const Registry& registry, const Cache& cache, const NodeRecord* n) {
  if (!n || n->key.empty()) return nullptr;
  const auto entry = cache.lookup(n->key);
  if (!entry) return nullptr;
  for (std::size_t o = 0; o < entry->outputs.size(); ++o)
    if (entry->outputs[o].name == "jr_table") {
      try {
        return std::dynamic_pointer_cast<const Table>(cache.load(registry, *entry, o));
      } catch (const std::exception&) {
        return nullptr;
      }
    }
  return nullptr;
}

}  // namespace

fs::path prepare_demo(const fs::path& dir) {
  fs::create_directories(dir);
  write_text(dir / kLevel1GraphName, kLevel1GraphYaml);
  const fs::path graph = dir / "demo.yaml";
  write_text(graph, kDemoGraphYaml);
  return graph;
}

std::string demo_summary(const Registry& registry, const Cache& cache, const RunReport& report, const fs::path& dir) {
  std::ostringstream s;
  s << "ParaView-ready files (patient_mesh.vtu: cell data jacobian_ratio, q, invalid; point data node_error, "
       "surface_error):\n";
  for (const auto& o : report.outputs) {
    const auto ext = fs::path(o.path).extension().string();
    if ((o.status == "written" || o.status == "unchanged") && (ext == ".vtu" || ext == ".vtp" || ext == ".mha"))
      s << "  " << fs::relative(o.path, dir).string() << "\n";
  }
  s << "FE solver files:";
  for (const auto& o : report.outputs) {
    const auto ext = fs::path(o.path).extension().string();
    if ((o.status == "written" || o.status == "unchanged") && (ext == ".inp" || ext == ".feb"))
      s << "  " << fs::relative(o.path, dir).string() << (ext == ".inp" ? " (Abaqus)" : " (FEBio)");
  }
  s << "\n";
  const auto* node = find_node(report, "level1/node_error");
  s << "node error against the known truth (" << number(node, "stats.count", 0) << " nodes): mean "
    << number(node, "stats.mean") << " mm, median " << number(node, "stats.median") << ", p95 "
    << number(node, "stats.p95") << ", max " << number(node, "stats.max") << "\n";
  const auto* surface = find_node(report, "level1/surface_error");
  s << "surface error (" << number(surface, "stats.count", 0) << " boundary nodes to the patient's surface): mean "
    << number(surface, "stats.mean") << " mm, p95 " << number(surface, "stats.p95") << ", max "
    << number(surface, "stats.max") << "\n";
  s << "Jacobian ratio, % of elements (thesis Table 6.2):\n";
  const std::pair<const char*, const char*> rows[] = {
      {"atlas", "level1/atlas_quality"}, {"before repair", "level1/warped_quality"}, {"after repair", "level1/quality"}};
  bool header = false;
  for (const auto& [label, id] : rows) {
    const auto table = jr_table(registry, cache, find_node(report, id));
    if (!table) {
      s << "  " << label << ": not available (the node did not run or its result was not cached)\n";
      continue;
    }
    char buf[64];
    if (!header) {
      std::snprintf(buf, sizeof buf, "  %-14s", "");
      s << buf;
      for (const auto& row : table->cells) std::snprintf(buf, sizeof buf, " %9s", row[0].c_str()), s << buf;
      s << "\n";
      header = true;
    }
    std::snprintf(buf, sizeof buf, "  %-14s", label);
    s << buf;
    for (const auto& row : table->cells) std::snprintf(buf, sizeof buf, " %9.2f", std::stod(row[2])), s << buf;
    s << "\n";
  }
  const auto* repair = find_node(report, "level1/repair");
  s << "repair: invalid " << number(repair, "stats.invalid_before", 0) << " -> " << number(repair, "stats.invalid_after", 0)
    << ", JR < 0.03 " << number(repair, "stats.poor_before", 0) << " -> " << number(repair, "stats.poor_after", 0) << "\n";
  return s.str();
}

}  // namespace mf
