// mesh.surface_distance: distances of mesh nodes to a triangle surface (e.g. skin nodes to the skin isosurface).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/mesh.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::mesh {

struct SurfaceDistanceIn {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Surface> surface;
  std::shared_ptr<const Image> within;
};
struct SurfaceDistanceOut {
  std::shared_ptr<const Mesh> mesh;
  std::shared_ptr<const Scalars> stats;
};
struct SurfaceDistanceParams {
  std::string node_set;               ///< "" = the nodes chosen by `nodes`
  std::string nodes = "boundary";     ///< boundary | all, when node_set is empty
  std::string array = "surface_distance";
};

/// The nodes a surface_distance or label_nodes run measures: the named set, else the boundary nodes (of
/// the volume elements; the nodes of triangles and quads when there are none), else all; sorted.
std::vector<std::int64_t> select_nodes(const Mesh& mesh, const std::string& node_set, const std::string& nodes);

/// Distance statistics (mm) of unsigned distances `d` and their signed values `s`: mean, median, p95
/// (linear between order statistics), max, sigma (population standard deviation), signed_mean, count.
Scalars distance_stats(std::vector<double> d, const std::vector<double>& s);

SurfaceDistanceOut surface_distance_run(const SurfaceDistanceIn& in, const SurfaceDistanceParams& p, const Context& ctx);
NodeType surface_distance_node();

}  // namespace mf::nodes::mesh
