// nodes/types/grid.cpp: require_same_grid, the one check of inputs that must share a grid.
#include "nodes/types/grid.h"

#include <catch2/catch.hpp>

#include "framework/error.h"

namespace mf {
namespace {

Grid grid_of(std::int64_t nx, std::int64_t ny, std::int64_t nz) {
  Grid g;
  g.dims = {nx, ny, nz};
  return g;
}

std::pair<std::string, std::string> refusal(const Grid& a, const Grid& b) {
  try {
    require_same_grid(a, b, "input 'mask'", "input 'image'");
  } catch (const Error& e) {
    return {e.what(), e.help()};
  }
  return {};
}

TEST_CASE("grids equal to 1e-4 pass the same-grid check", "[grid]") {
  Grid a = grid_of(4, 3, 2), b = a;
  b.spacing[0] += 5e-5;
  b.origin[2] -= 5e-5;
  b.direction[1] += 5e-5;
  CHECK_NOTHROW(require_same_grid(a, b, "input 'mask'", "input 'image'"));
}

TEST_CASE("a grid of other dims is refused naming both grids and how to fix it", "[grid]") {
  const auto [what, help] = refusal(grid_of(2, 1, 1), grid_of(4, 1, 1));
  CHECK(what == "input 'mask' (2x1x1 @ 1x1x1 mm) is not on the grid of input 'image' (4x1x1 @ 1x1x1 mm): the dims differ");
  CHECK(help == "resample input 'mask' onto the grid of input 'image', or connect inputs that share one grid");
}

TEST_CASE("the refusal says which part of the geometry differs", "[grid]") {
  const Grid a = grid_of(4, 3, 2);
  Grid spacing = a, origin = a, direction = a;
  spacing.spacing[1] = 2;
  origin.origin = {0, 0, 0.5};
  direction.direction = {0, 1, 0, 1, 0, 0, 0, 0, 1};
  CHECK(refusal(spacing, a).first ==
        "input 'mask' (4x3x2 @ 1x2x1 mm) is not on the grid of input 'image' (4x3x2 @ 1x1x1 mm): the spacings differ");
  CHECK(refusal(origin, a).first == "input 'mask' (4x3x2 @ 1x1x1 mm) is not on the grid of input 'image' "
                                    "(4x3x2 @ 1x1x1 mm): the origins differ (0, 0, 0.5 vs 0, 0, 0 mm)");
  CHECK(refusal(direction, a).first ==
        "input 'mask' (4x3x2 @ 1x1x1 mm) is not on the grid of input 'image' (4x3x2 @ 1x1x1 mm): the directions differ");
}

}  // namespace
}  // namespace mf

namespace mf {

TEST_CASE("decoding a grid whose dimensions would overflow the voxel count is refused", "[grid]") {
  // Found by fuzz_mfv: voxel_count() multiplied them as signed integers (undefined behaviour).
  ByteWriter w;
  w.put(std::array<std::int64_t, 3>{4, 8102099357864587268, 0});
  w.put(std::array<double, 3>{1, 1, 1});
  w.put(std::array<double, 3>{0, 0, 0});
  w.put(std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1});
  ByteReader r(w.buffer());
  CHECK_THROWS_WITH(Grid::decode(r), "an encoded grid has impossible dimensions 4 x 8102099357864587268 x 0");
  ByteWriter ok;
  grid_of(3, 4, 5).encode(ok);
  ByteReader r2(ok.buffer());
  CHECK(Grid::decode(r2).dims == std::array<std::int64_t, 3>{3, 4, 5});
}

}  // namespace mf
