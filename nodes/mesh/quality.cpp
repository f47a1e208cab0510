#include "nodes/mesh/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/param.h"
#include "nodes/mesh/jacobian.h"

namespace mf::nodes::mesh {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kBinLabels[6] = {"< 0.03", "0.03 - 0.2", "0.2 - 0.4", "0.4 - 0.6", "0.6 - 0.8", "0.8 - 1.0"};

// Replaces (or appends) a one-component cell array.
void put_cell_array(Mesh& mesh, const std::string& name, std::vector<double> values) {
  auto it = std::find_if(mesh.cell_data.begin(), mesh.cell_data.end(), [&](const auto& a) { return a.name == name; });
  if (it == mesh.cell_data.end()) it = mesh.cell_data.insert(mesh.cell_data.end(), DataArray{name, 1, {}});
  it->components = 1;
  it->values = std::move(values);
}

void drop_cell_array(Mesh& mesh, const std::string& name) {
  std::erase_if(mesh.cell_data, [&](const auto& a) { return a.name == name; });
}

std::string mismatch(const char* what, std::size_t mesh, std::size_t atlas) {
  return std::string("the atlas mesh does not match the mesh: ") + what + " " + std::to_string(mesh) +
         " in the mesh, " + std::to_string(atlas) + " in the atlas";
}

}  // namespace

int jr_bin(double jacobian_ratio) {
  int bin = 0;
  for (int b = 1; b < static_cast<int>(kJrBinEdges.size()); ++b)
    if (jacobian_ratio >= kJrBinEdges[b]) bin = b;
  return bin;
}

void require_same_topology(const Mesh& mesh, const Mesh& atlas) {
  const char* help = "give the atlas mesh this mesh was warped from (mesh.warp keeps nodes and elements in order)";
  if (mesh.points.size() != atlas.points.size()) throw Error(mismatch("nodes", mesh.points.size(), atlas.points.size()), help);
  if (mesh.cell_count() != atlas.cell_count()) throw Error(mismatch("elements", mesh.cell_count(), atlas.cell_count()), help);
  for (std::size_t c = 0; c < mesh.cell_count(); ++c) {
    bool same = mesh.cell_types[c] == atlas.cell_types[c] && mesh.offsets[c + 1] == atlas.offsets[c + 1] &&
                std::equal(mesh.connectivity.begin() + mesh.offsets[c], mesh.connectivity.begin() + mesh.offsets[c + 1],
                           atlas.connectivity.begin() + atlas.offsets[c]);
    if (!same)
      throw Error("the atlas mesh does not match the mesh: element " + std::to_string(c) +
                      " (0-based) has other nodes or another type in the atlas",
                  help);
  }
}

QualityOut quality_run(const QualityIn& in, const QualityParams&, const Context&) {
  const Mesh& m = *in.mesh;
  if (in.atlas) require_same_topology(m, *in.atlas);
  const auto quality = mesh_quality(m);
  const auto atlas_quality = in.atlas ? mesh_quality(*in.atlas) : std::vector<ElementQuality>{};

  const std::size_t n = m.cell_count();
  std::vector<double> min_det(n, kNaN), ratio(n, kNaN), scaled(n, kNaN), invalid(n, 0.0), q(n, kNaN);
  std::array<std::size_t, 6> bins{};
  std::size_t solids = 0, hexahedra = 0, wedges = 0, tetrahedra = 0, bad = 0, q_count = 0, q_undefined = 0;
  double jr_min = std::numeric_limits<double>::infinity(), jr_sum = 0, q_sum = 0;
  double sj_min = std::numeric_limits<double>::infinity(), q_min = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < n; ++c) {
    const CellType type = m.cell_types[c];
    if (!is_solid(type)) continue;
    ++solids;
    hexahedra += type == CellType::Hexahedron;
    wedges += type == CellType::Wedge;
    tetrahedra += type == CellType::Tetra;
    const auto& e = quality[c];
    min_det[c] = e.min_det;
    ratio[c] = e.jacobian_ratio;
    scaled[c] = e.scaled_jacobian;
    invalid[c] = e.min_det <= 0 ? 1.0 : 0.0;
    bad += e.min_det <= 0;
    ++bins[jr_bin(e.jacobian_ratio)];
    jr_min = std::min(jr_min, e.jacobian_ratio);
    jr_sum += e.jacobian_ratio;
    sj_min = std::min(sj_min, e.scaled_jacobian);
    if (in.atlas) {
      const double reference = atlas_quality[c].jacobian_ratio;
      if (reference > 0) {
        q[c] = e.jacobian_ratio / reference;  // thesis eq. 6.2
        q_sum += q[c];
        q_min = std::min(q_min, q[c]);
        ++q_count;
      } else {
        ++q_undefined;
      }
    }
  }
  if (solids == 0)
    throw Error("the mesh has no volume elements (hexahedra, wedges or tetrahedra), so no Jacobian to measure",
                "mesh.quality measures FE volume meshes; a surface mesh has no corner Jacobians");

  auto out = std::make_shared<Mesh>(m);
  put_cell_array(*out, "min_det", std::move(min_det));
  put_cell_array(*out, "jacobian_ratio", std::move(ratio));
  put_cell_array(*out, "scaled_jacobian", std::move(scaled));
  put_cell_array(*out, "invalid", std::move(invalid));
  if (in.atlas) put_cell_array(*out, "q", std::move(q));
  else drop_cell_array(*out, "q");  // a stale q from an earlier run would no longer match

  auto table = std::make_shared<Table>();
  table->columns = {"jr", "elements", "percent"};
  for (int b = 0; b < 6; ++b)
    table->cells.push_back({kBinLabels[b], param_text(static_cast<std::int64_t>(bins[b])),
                            param_text(100.0 * static_cast<double>(bins[b]) / static_cast<double>(solids))});

  auto stats = std::make_shared<Scalars>();
  stats->set("elements", static_cast<double>(solids))
      .set("hexahedra", static_cast<double>(hexahedra))
      .set("wedges", static_cast<double>(wedges))
      .set("tetrahedra", static_cast<double>(tetrahedra))
      .set("invalid", static_cast<double>(bad))
      .set("poor", static_cast<double>(bins[0]))
      .set("jr_min", jr_min)
      .set("jr_mean", jr_sum / static_cast<double>(solids))
      .set("scaled_jacobian_min", sj_min);
  if (in.atlas) {
    // thesis eq. 6.3 over the elements whose atlas JR is positive (q is undefined for the others)
    stats->set("epsilon", q_count ? 1.0 - q_sum / static_cast<double>(q_count) : kNaN)
        .set("q_min", q_count ? q_min : kNaN)
        .set("q_undefined", static_cast<double>(q_undefined));
  }
  return {out, table, stats};
}

NodeType quality_node() {
  return NodeSpec<QualityIn, QualityOut, QualityParams>("mesh.quality", 1)
      .doc("Regularity and shape quality of every hexahedron, wedge and tetrahedron: corner Jacobians, Jacobian "
           "ratio JR = min/max corner value, scaled Jacobian; with the atlas, q = JRmin / JRmin(atlas) and "
           "epsilon = 1 - mean q (thesis sections 4.5 and 6.1.2).")
      .input("mesh", &QualityIn::mesh, "volume mesh to measure (VTK node order)")
      .optional_input("atlas", &QualityIn::atlas, "the mesh it was warped from (same nodes and elements): adds q and epsilon")
      .output("mesh", &QualityOut::mesh,
              "the mesh with cell data min_det, jacobian_ratio, scaled_jacobian, invalid (1 = a corner <= 0) "
              "and q (with the atlas); NaN on surface cells")
      .output("jr_table", &QualityOut::jr_table,
              "percent of volume elements per JR bin: < 0.03, 0.03-0.2, 0.2-0.4, 0.4-0.6, 0.6-0.8, 0.8-1.0")
      .output("stats", &QualityOut::stats,
              "elements, hexahedra, wedges, tetrahedra, invalid, poor (JR < 0.03), jr_min, jr_mean, "
              "scaled_jacobian_min; with the atlas epsilon, q_min, q_undefined")
      .run(&quality_run);
}

}  // namespace mf::nodes::mesh
