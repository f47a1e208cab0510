// The skin isosurface of the shared colin27 T1 (../shared/data/mr/colin27_t1.nii.gz), voxelised back and
// measured; skips when the data is absent.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "framework/registry.h"
#include "nodes/image/isosurface.h"
#include "nodes/io/convert.h"
#include "nodes/io/register_io.h"
#include "nodes/mesh/surface_distance.h"
#include "nodes/mesh/voxelize.h"
#include "nodes/types/register_types.h"
#include "nodes/types/surface_measures.h"

using namespace mf;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// V - E + F of a closed surface: 2 - 2 genus.
std::int64_t euler_characteristic(const Surface& s) {
  std::vector<std::pair<std::int64_t, std::int64_t>> edges;
  for (const auto& t : s.triangles)
    for (int e = 0; e < 3; ++e) edges.emplace_back(std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  const auto n_edges = std::unique(edges.begin(), edges.end()) - edges.begin();
  return static_cast<std::int64_t>(s.points.size()) - n_edges + static_cast<std::int64_t>(s.triangles.size());
}

}  // namespace

TEST_CASE("the skin isosurface of colin27 at 10.5 after a 1 mm blur is one closed outward sphere-like surface, and voxelises back onto itself", "[mesh][surface][shared]") {
  const auto path = std::filesystem::path(MF_SHARED_DATA) / "mr" / "colin27_t1.nii.gz";
  if (!std::filesystem::exists(path)) {
    WARN("skipped: " << path << " absent");
    return;
  }
  static Registry registry;
  register_types(registry);
  register_io_formats(registry);
  const auto image = std::dynamic_pointer_cast<const Image>(nodes::io::read_any(registry, path));
  REQUIRE(image);

  // colin27's air is zeroed; 10.5 lies above it and below the dark skull and CSF (at 20.5 the skull's
  // inner surface joins the skin through the orbits and the sinuses and the area more than doubles);
  // the 1 mm blur closes the small tunnels of the unsmoothed surface (its genus is 89)
  auto t0 = std::chrono::steady_clock::now();
  const auto skin = nodes::image::isosurface_run({image}, {.threshold = 10.5, .sigma_mm = 1.0}, null_context());
  const double iso_s = seconds_since(t0);
  const Surface& s = *skin.surface;
  std::int32_t components = 0;
  triangle_components(s, components);
  std::cout << "colin27 skin at 10.5, sigma 1 mm: " << s.triangles.size() << " triangles, " << s.points.size() << " points, "
            << skin.stats->get("components").value() << " components before keeping the largest, area "
            << skin.stats->get("area").value() << " mm^2, volume " << skin.stats->get("volume").value()
            << " mm^3, Euler characteristic " << euler_characteristic(s) << ", " << iso_s << " s\n";
  CHECK(components == 1);
  CHECK(open_edges(s) == 0);
  CHECK(euler_characteristic(s) == 2);  // a topological sphere
  CHECK(skin.stats->get("volume").value() > 3.0e6);  // a head and neck, outward: litres, positive
  CHECK(skin.stats->get("volume").value() < 6.0e6);
  CHECK(s.triangles.size() > 300000);

  t0 = std::chrono::steady_clock::now();
  const auto voxels = nodes::mesh::voxelize_run({skin.surface, nullptr, image}, {}, null_context());
  const double vox_s = seconds_since(t0);
  const auto back = nodes::image::isosurface_run({voxels.image}, {.threshold = 0.5}, null_context());
  auto cloud = std::make_shared<Mesh>();
  cloud->points = back.surface->points;
  nodes::mesh::SurfaceDistanceParams all;
  all.nodes = "all";
  t0 = std::chrono::steady_clock::now();
  const auto d = nodes::mesh::surface_distance_run({cloud, skin.surface, nullptr}, all, null_context());
  const double dist_s = seconds_since(t0);
  std::cout << "voxelised on its own grid in " << vox_s << " s; the re-extracted skin's " << cloud->points.size()
            << " vertices are " << d.stats->get("mean").value() << " mm (mean), " << d.stats->get("p95").value()
            << " mm (p95), " << d.stats->get("max").value() << " mm (max) from it, measured in " << dist_s << " s\n";
  CHECK(d.stats->get("p95").value() < 0.5);
  CHECK(d.stats->get("max").value() < 1.0);
  CHECK(voxels.stats->get("volume").value() ==
        Approx(skin.stats->get("volume").value()).epsilon(0.01));
}
