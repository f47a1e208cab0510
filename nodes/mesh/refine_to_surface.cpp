#include "nodes/mesh/refine_to_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/param.h"
#include "nodes/mesh/surface_fit.h"

namespace mf::nodes::mesh {

namespace {

struct Errors {
  double mean = 0, max = 0, sigma = 0;
};

Errors errors_of(const std::vector<Point>& points, const std::vector<std::int64_t>& nodes, const SurfaceLocator& surface) {
  Errors e;
  if (nodes.empty()) return e;
  double sum = 0, sum2 = 0;
  for (auto n : nodes) {
    const double d = surface.nearest(points[n]).distance;
    sum += d, sum2 += d * d;
    e.max = std::max(e.max, d);
  }
  const double count = static_cast<double>(nodes.size());
  e.mean = sum / count;
  e.sigma = std::sqrt(std::max(0.0, sum2 / count - e.mean * e.mean));
  return e;
}

std::string set_names(const Mesh& mesh) {
  std::string names;
  for (const auto& [name, nodes] : mesh.node_sets) names += (names.empty() ? "" : ", ") + name;
  return names.empty() ? "none" : names;
}

// One set and its surface: the nodes within max_distance_mm are fitted, the rest (parts of the model the
// image does not show, say) only follow.
struct Pairing {
  std::string set;
  std::unique_ptr<SurfaceLocator> surface;
  std::vector<std::int64_t> fitted;
  std::size_t excluded = 0;
  Errors before, after;
};

Pairing pair_set(const Mesh& mesh, const std::string& set, const Surface& surface, const char* port,
                 double max_distance) {
  const auto it = mesh.node_sets.find(set);
  if (it == mesh.node_sets.end())
    throw Error("the mesh has no node set '" + set + "' to fit to input '" + port + "' (its node sets: " +
                    set_names(mesh) + ")",
                "label the nodes first (mesh.label_nodes) or name an existing set in the param for this input");
  Pairing p{set, std::make_unique<SurfaceLocator>(surface), {}, 0, {}, {}};
  double nearest = std::numeric_limits<double>::infinity();
  for (auto n : it->second) {
    const double d = p.surface->nearest(mesh.points[n]).distance;
    nearest = std::min(nearest, d);
    if (d <= max_distance) p.fitted.push_back(n);
    else ++p.excluded;
  }
  if (p.fitted.empty())
    throw Error("none of the " + std::to_string(it->second.size()) + " nodes of set '" + set + "' is within " +
                    param_text(max_distance) + " mm of input '" + port + "' (the nearest is " + param_text(nearest) +
                    " mm away)",
                "align the mesh to the surface first (mesh.align) and check its units (a mesh read in metres is "
                "1000x too small), or raise max_distance_mm");
  return p;
}

}  // namespace

RefineOut refine_to_surface_run(const RefineIn& in, const RefineParams& p, const Context& ctx) {
  const Mesh& mesh = *in.mesh;
  std::vector<Pairing> pairings;
  pairings.push_back(pair_set(mesh, p.set, *in.surface, "surface", p.max_distance_mm));
  if (in.surface2) pairings.push_back(pair_set(mesh, p.set2, *in.surface2, "surface2", p.max_distance_mm));

  std::vector<Point> points = mesh.points;
  std::vector<FitTarget> targets;
  for (auto& pairing : pairings) {
    pairing.before = errors_of(points, pairing.fitted, *pairing.surface);
    targets.push_back({pairing.surface.get(), pairing.fitted});
  }

  // The FFD box: the mesh's bounding box and a margin, fixed for all levels (thesis 5.2.2.1).
  Point lower, upper;
  lower.fill(std::numeric_limits<double>::infinity());
  upper.fill(-std::numeric_limits<double>::infinity());
  for (const auto& x : points)
    for (int a = 0; a < 3; ++a) lower[a] = std::min(lower[a], x[a]), upper[a] = std::max(upper[a], x[a]);
  for (int a = 0; a < 3; ++a) {
    const double margin = p.margin_fraction * (upper[a] - lower[a]);
    lower[a] -= margin, upper[a] += margin;
  }

  FfdFitOptions options;
  options.bound_fraction = p.bound_fraction;
  options.iterations = p.iterations;
  options.smoothness = p.smoothness;
  double spacing = p.spacing_mm, first_energy = 0, last_energy = 0;
  for (int level = 0; level < p.levels; ++level, spacing /= 2) {
    const Grid lattice = box_lattice(lower, upper, spacing);
    for (int f = 0; f < p.ffds_per_level; ++f) {
      ctx.check_cancelled();
      const auto fit = fit_elementary_ffd(points, targets, lattice, options);
      if (level == 0 && f == 0) first_energy = fit.energy_before;
      last_energy = fit.energy_after;
      ctx.log("level " + std::to_string(level + 1) + " (" + param_text(spacing) + " mm) ffd " + std::to_string(f + 1) +
              ": mean distance " + param_text(fit.energy_before) + " -> " + param_text(fit.energy_after) + " mm in " +
              std::to_string(fit.iterations) + " iterations");
    }
  }

  double largest_move = 0;
  for (std::size_t n = 0; n < points.size(); ++n)
    largest_move = std::max(largest_move, std::hypot(points[n][0] - mesh.points[n][0], points[n][1] - mesh.points[n][1],
                                                     points[n][2] - mesh.points[n][2]));
  auto table = std::make_shared<Table>();
  table->columns = {"set", "nodes fitted", "nodes excluded", "mean before", "max before", "sigma before",
                    "mean after", "max after", "sigma after"};
  auto stats = std::make_shared<Scalars>();
  for (auto& pairing : pairings) {
    pairing.after = errors_of(points, pairing.fitted, *pairing.surface);
    table->cells.push_back({pairing.set, param_text(static_cast<std::int64_t>(pairing.fitted.size())),
                            param_text(static_cast<std::int64_t>(pairing.excluded)), param_text(pairing.before.mean),
                            param_text(pairing.before.max), param_text(pairing.before.sigma),
                            param_text(pairing.after.mean), param_text(pairing.after.max),
                            param_text(pairing.after.sigma)});
    stats->set(pairing.set + "_mean_before", pairing.before.mean, "mm")
        .set(pairing.set + "_mean_after", pairing.after.mean, "mm")
        .set(pairing.set + "_max_after", pairing.after.max, "mm")
        .set(pairing.set + "_excluded", static_cast<double>(pairing.excluded));
  }
  stats->set("energy_before", first_energy, "mm").set("energy_after", last_energy, "mm").set("max_node_move", largest_move, "mm");

  auto out = std::make_shared<Mesh>(mesh);
  out->points = std::move(points);
  return {out, table, stats};
}

NodeType refine_to_surface_node() {
  return NodeSpec<RefineIn, RefineOut, RefineParams>("mesh.refine_to_surface", 1)
      .doc("Atlas refinement (thesis chapter 5): the mesh is embedded in levels of cubic B-spline FFDs over its "
           "bounding box; each FFD is fitted by L-BFGS-B to bring a node set onto its surface (mean point-to-"
           "surface distance, exact closest points, eq. 5.1) with control displacements bounded by "
           "bound_fraction x spacing so it is diffeomorphic; the FFDs are composed and move every node.")
      .input("mesh", &RefineIn::mesh, "volume mesh, world mm, roughly aligned to the surfaces (mesh.align)")
      .input("surface", &RefineIn::surface, "the surface that node set 'set' should lie on (e.g. the skin isosurface)")
      .optional_input("surface2", &RefineIn::surface2, "a second surface, for node set 'set2' (e.g. the bone)")
      .output("mesh", &RefineOut::mesh, "the refined mesh (same topology, sets and data)")
      .output("errors", &RefineOut::errors,
              "per set, point-to-surface distance of its fitted nodes before and after, mean / max / sigma in mm "
              "(thesis Table 5.1)")
      .output("stats", &RefineOut::stats,
              "<set>_mean_before, <set>_mean_after, <set>_max_after, <set>_excluded per set; energy_before/after "
              "(mean smoothed distance of all fitted nodes), max_node_move (mm)")
      .param("set", &RefineParams::set, "", any_value(), "node set fitted to 'surface'")
      .param("set2", &RefineParams::set2, "", any_value(), "node set fitted to 'surface2' (when given)")
      .param("spacing_mm", &RefineParams::spacing_mm, "mm", at_least(0.5),
             "control spacing of the first level, halved at each next one (thesis: 25 mm)")
      .param("levels", &RefineParams::levels, "", in_range(1, 8), "FFD levels (thesis: 3)")
      .param("ffds_per_level", &RefineParams::ffds_per_level, "", in_range(1, 20),
             "elementary FFDs composed per level, for large deformations (thesis: 3)")
      .param("iterations", &RefineParams::iterations, "", in_range(1, 1000), "L-BFGS-B iterations per FFD (thesis: 20)")
      .param("bound_fraction", &RefineParams::bound_fraction, "", in_range(0.01, 0.4),
             "bound on each control displacement as a fraction of the spacing; 0.4 keeps each FFD diffeomorphic")
      .param("margin_fraction", &RefineParams::margin_fraction, "", in_range(0, 2),
             "the FFD box is the mesh's bounding box grown by this fraction on each side (thesis: 0.1)")
      .param("max_distance_mm", &RefineParams::max_distance_mm, "mm", at_least(0),
             "nodes of a set farther than this from its surface at the start are not fitted (parts of the model "
             "outside the image); counted in <set>_excluded")
      .param("smoothness", &RefineParams::smoothness, "mm", at_least(0),
             "weight of the FFD's membrane energy (squared control-point differences over the spacing, per "
             "fitted node) against the mean distance: 0 = the thesis's pure distance fit; raise it when the "
             "mesh starts far from the surface or few nodes pin a region, so the fit bends less and thin "
             "elements stay valid")
      .run(&refine_to_surface_run);
}

}  // namespace mf::nodes::mesh
