#include "nodes/io/mesh_checks.h"

#include <algorithm>

#include "framework/error.h"
#include "nodes/mesh/jacobian.h"

namespace mf::nodes::io {

void require_not_empty(const Mesh& mesh, const std::filesystem::path& path) {
  if (!mesh.points.empty() && mesh.cell_count() > 0) return;
  throw Error("'" + path.string() + "' holds " +
                  (mesh.points.empty() ? std::string("no nodes") : std::to_string(mesh.points.size()) + " nodes") +
                  (mesh.cell_count() == 0 ? " and no elements" : " and " + std::to_string(mesh.cell_count()) + " elements"),
              "check that it is the mesh you meant (an empty or cut file reads as no mesh); if an empty mesh is meant, "
              "give the read option allow_empty: true");
}

std::vector<std::int64_t> inverted_elements(const Mesh& mesh) {
  std::vector<std::int64_t> out;
  auto quality = nodes::mesh::mesh_quality(mesh);
  for (std::size_t c = 0; c < quality.size(); ++c)
    if (nodes::mesh::is_solid(mesh.cell_types[c]) && quality[c].min_det <= 0) out.push_back(static_cast<std::int64_t>(c));
  return out;
}

std::string inverted_warning(const Mesh& mesh, const std::filesystem::path& path) {
  auto bad = inverted_elements(mesh);
  if (bad.empty()) return {};
  return "warning: '" + path.string() + "': " + std::to_string(bad.size()) + " of " +
         std::to_string(mesh.cell_count()) +
         " elements are inverted or degenerate (a corner Jacobian <= 0), the first is element " +
         std::to_string(bad.front() + 1) + " (1-based, in file order)\n" +
         "help: check the element node order the file was written with; morphflow keeps the elements as they are";
}

std::vector<std::int64_t> sorted_unique(std::vector<std::int64_t> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

void finish_mesh(Mesh& mesh, const std::filesystem::path& path, double scale, const Context& ctx) {
  if (scale != 1.0)
    for (auto& p : mesh.points)
      for (auto& x : p) x *= scale;
  for (auto& [name, ids] : mesh.node_sets) ids = sorted_unique(std::move(ids));
  for (auto& [name, ids] : mesh.element_sets) ids = sorted_unique(std::move(ids));
  try {
    mesh.validate();
  } catch (const Error& e) {
    throw Error("'" + path.string() + "': " + e.what(), e.help());
  }
  auto warning = inverted_warning(mesh, path);
  if (!warning.empty()) ctx.log(warning);
}

}  // namespace mf::nodes::io
