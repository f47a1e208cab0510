#include "nodes/mesh/repair.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "nodes/mesh/jacobian.h"
#include "nodes/mesh/repair_regions.h"

namespace mf::nodes::mesh {

namespace {

// mesh.quality's cell arrays: they describe the nodes before the repair, so they are dropped.
const char* const kStaleArrays[] = {"min_det", "jacobian_ratio", "scaled_jacobian", "invalid", "q"};
// Elements listed by number in a message before it says "and N more".
constexpr std::size_t kListed = 12;

struct Counts {
  std::size_t invalid = 0, poor = 0;
  std::vector<std::int64_t> bad;  ///< invalid or JR < jr_min, increasing
};

Counts count_bad(const Mesh& m, double jr_min) {
  Counts out;
  const auto quality = mesh_quality(m);
  for (std::size_t c = 0; c < m.cell_count(); ++c) {
    if (!is_solid(m.cell_types[c])) continue;
    const bool invalid = quality[c].min_det <= 0, poor = quality[c].jacobian_ratio < jr_min;
    out.invalid += invalid;
    out.poor += poor;
    if (invalid || poor) out.bad.push_back(static_cast<std::int64_t>(c));
  }
  return out;
}

std::string list(const std::vector<std::int64_t>& ids) {
  std::ostringstream s;
  for (std::size_t i = 0; i < std::min(ids.size(), kListed); ++i) s << (i ? ", " : "") << ids[i];
  if (ids.size() > kListed) s << " and " << ids.size() - kListed << " more";
  return s.str();
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// How every node may move: free, unless in a surface set (then sliding or fixed).
std::vector<Projector> node_motions(const Mesh& m, const NodeCells& around, const RepairParams& p) {
  std::vector<Projector> motion(m.points.size(), kFree);
  for (const auto& name : p.surface_sets) {
    const auto it = m.node_sets.find(name);
    if (it == m.node_sets.end()) {
      std::string have;
      for (const auto& [set, nodes] : m.node_sets) have += (have.empty() ? "" : ", ") + set;
      throw Error("surface_sets names node set '" + name + "', which the mesh does not have (it has " +
                      (have.empty() ? std::string("none") : have) + ")",
                  "name the mesh's boundary node sets (e.g. from mesh.label_nodes), or leave surface_sets empty");
    }
    for (auto n : it->second)
      motion[n] = p.surface_motion == "fixed" ? kFixed : surface_projector(m, around, n);
  }
  return motion;
}

bool is_fixed(const Projector& p) { return std::all_of(p.begin(), p.end(), [](double v) { return v == 0; }); }

struct RegionReport {
  std::vector<std::int64_t> cells;  ///< the elements the region's movable nodes touched at the end
  int iterations = 0, rings = 0;
};

// Thesis steps 3-4 on one region: optimise its bad elements' nodes; while it is not fixed and steps are
// left, grow it by a ring of neighbour nodes ("or if necessary their surrounding nodes").
RegionReport repair_region(Mesh& mesh, const NodeCells& around, const std::vector<std::int64_t>& elements,
                           const std::vector<Projector>& motion, const RepairParams& p) {
  RegionReport report;
  std::vector<std::int64_t> members, movable, local;
  for (auto c : elements) members.insert(members.end(), mesh.connectivity.begin() + mesh.offsets[c],
                                         mesh.connectivity.begin() + mesh.offsets[c + 1]);
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
  for (auto n : members)
    if (!is_fixed(motion[n])) movable.push_back(n);
  const RepairSchedule schedule{p.jr_min, p.max_step_mm, p.max_iterations};
  int budget = p.max_iterations;
  while (true) {
    std::vector<Projector> projectors;
    for (auto n : movable) projectors.push_back(motion[n]);
    auto problem = region_problem(mesh, around, movable, projectors, report.cells, local);
    const auto outcome = optimise_region(problem, schedule, budget);
    for (std::size_t i = 0; i < problem.movable; ++i) mesh.points[local[i]] = problem.x[i];
    report.iterations += outcome.iterations;
    budget -= outcome.iterations;
    // fixed only if every bad element is among those the movable nodes touch (one whose nodes are all
    // fixed is not, and a ring may free it)
    const bool covered = std::all_of(elements.begin(), elements.end(), [&](std::int64_t c) {
      return std::binary_search(report.cells.begin(), report.cells.end(), c);
    });
    if ((covered && outcome.fixed()) || budget <= 0 || report.rings >= p.max_rings) break;
    const auto ring = neighbour_ring(mesh, around, members);
    std::size_t added = 0;
    for (auto n : ring)
      if (!is_fixed(motion[n])) movable.push_back(n), ++added;
    members.insert(members.end(), ring.begin(), ring.end());
    std::sort(members.begin(), members.end());
    ++report.rings;
    if (added == 0) break;
  }
  return report;
}

}  // namespace

RepairOut repair_run(const RepairIn& in, const RepairParams& p, const Context& ctx) {
  const Mesh& m = *in.mesh;
  const NodeCells around(m);
  const auto motion = node_motions(m, around, p);
  const Counts before = count_bad(m, p.jr_min);
  const auto regions = connected_elements(m, around, before.bad);

  auto out = std::make_shared<Mesh>(m);
  std::vector<RegionReport> reports;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    ctx.check_cancelled();
    reports.push_back(repair_region(*out, around, regions[r], motion, p));
    ctx.progress(static_cast<double>(r + 1) / static_cast<double>(regions.size()));
  }
  const Counts after = count_bad(*out, p.jr_min);

  // which regions still hold a bad element, and the cell arrays
  const std::size_t n = m.cell_count();
  std::vector<double> region_id(n, -1.0), unfixed(n, 0.0);
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (auto c : regions[r]) region_id[c] = static_cast<double>(r);
  for (auto c : after.bad) unfixed[c] = 1.0;
  std::size_t regions_unfixed = 0;
  int iterations = 0;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    iterations += reports[r].iterations;
    std::vector<std::int64_t> left;
    for (auto c : reports[r].cells)
      if (unfixed[c] != 0) left.push_back(c);
    for (auto c : regions[r])
      if (unfixed[c] != 0 && !std::binary_search(reports[r].cells.begin(), reports[r].cells.end(), c)) left.push_back(c);
    if (left.empty()) continue;
    ++regions_unfixed;
    std::sort(left.begin(), left.end());
    ctx.log("warning: mesh.repair: region " + std::to_string(r) + " (" + std::to_string(regions[r].size()) +
            " bad elements from element " + std::to_string(regions[r].front()) + ") is not fixed after " +
            std::to_string(reports[r].iterations) + " steps and " + std::to_string(reports[r].rings) +
            " rings: elements " + list(left) + " (0-based) are still invalid or have JR < " + number(p.jr_min) +
            "; the best state reached is kept");
  }

  double largest = 0;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& a = m.points[i];
    const auto& b = out->points[i];
    if (a == b) continue;
    ++moved;
    largest = std::max(largest, std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]));
  }
  ctx.log("mesh.repair: regions " + std::to_string(regions.size()) + ", invalid " + std::to_string(before.invalid) +
          " -> " + std::to_string(after.invalid) + ", JR < " + number(p.jr_min) + " " + std::to_string(before.poor) +
          " -> " + std::to_string(after.poor) + ", " + std::to_string(moved) + " nodes moved, at most " +
          number(largest) + " mm");

  if (regions_unfixed > 0 && p.on_failure == "error")
    throw Error("mesh.repair could not fix " + std::to_string(regions_unfixed) + " of " +
                    std::to_string(regions.size()) + " regions: elements " + list(after.bad) +
                    " (0-based) are still invalid or have JR < " + number(p.jr_min),
                "raise max_iterations or max_rings, let surface nodes slide (surface_motion: slide), or deform "
                "the mesh less (a smoother registration); on_failure: warn keeps the best state instead");

  for (const char* name : kStaleArrays)
    std::erase_if(out->cell_data, [&](const DataArray& a) { return a.name == name; });
  for (const char* name : {"repair_region", "repair_unfixed"})
    std::erase_if(out->cell_data, [&](const DataArray& a) { return a.name == name; });
  out->cell_data.push_back({"repair_region", 1, std::move(region_id)});
  out->cell_data.push_back({"repair_unfixed", 1, std::move(unfixed)});

  auto stats = std::make_shared<Scalars>();
  stats->set("invalid_before", static_cast<double>(before.invalid))
      .set("poor_before", static_cast<double>(before.poor))
      .set("invalid_after", static_cast<double>(after.invalid))
      .set("poor_after", static_cast<double>(after.poor))
      .set("regions", static_cast<double>(regions.size()))
      .set("regions_unfixed", static_cast<double>(regions_unfixed))
      .set("unfixed_elements", static_cast<double>(after.bad.size()))
      .set("iterations", static_cast<double>(iterations))
      .set("nodes_moved", static_cast<double>(moved))
      .set("max_move", largest, "mm");
  return {out, stats};
}

NodeType repair_node() {
  return NodeSpec<RepairIn, RepairOut, RepairParams>("mesh.repair", 1)
      .doc("Untangles invalid elements (a corner Jacobian <= 0) and lifts poor ones (JR < jr_min) by gradient "
           "ascent of the regularity, then the quality energy over local regions of bad elements, moving only "
           "their nodes (thesis section 4.5.2, eqs. 4.18-4.19).")
      .input("mesh", &RepairIn::mesh, "volume mesh to repair, world mm (e.g. mesh.warp's output)")
      .output("mesh", &RepairOut::mesh,
              "the mesh with repaired nodes; cell data repair_region (region index of the elements found bad, "
              "-1 elsewhere) and repair_unfixed (1 = still invalid or poor); mesh.quality's arrays are dropped")
      .output("stats", &RepairOut::stats,
              "invalid_before, poor_before, invalid_after, poor_after (poor: JR < jr_min, invalid ones "
              "included), regions, regions_unfixed, unfixed_elements, iterations, nodes_moved, max_move (mm)")
      .param("jr_min", &RepairParams::jr_min, "", in_range(0.0, 0.99),
             "elements with a Jacobian ratio below this are repaired (thesis: 0.03, ANSYS's 1/30)")
      .param("max_step_mm", &RepairParams::max_step_mm, "mm", at_least(1e-6),
             "largest move of any node in one gradient step (thesis: 0.1 mm)")
      .param("max_iterations", &RepairParams::max_iterations, "", at_least(0),
             "gradient steps per region, all rings together (thesis: 50)")
      .param("max_rings", &RepairParams::max_rings, "", in_range(0, 20),
             "rings of neighbour nodes added to a region when its own nodes cannot fix it")
      .param("surface_sets", &RepairParams::surface_sets, "", any_value(),
             "node sets (e.g. skin, bone) whose nodes must stay on the mesh's boundary surface")
      .choice("surface_motion", &RepairParams::surface_motion, {"slide", "fixed"},
              "slide: surface nodes move in the tangent plane of their boundary faces (along a crease line "
              "at a crease, not at all at a corner); fixed: they do not move")
      .choice("on_failure", &RepairParams::on_failure, {"warn", "error"},
              "a region that cannot be fixed: warn keeps the best state and logs a warning (regions_unfixed "
              "in stats); error fails the node")
      .run(&repair_run);
}

}  // namespace mf::nodes::mesh
