// SurfaceLocator benchmark: building the index of a skin-sized surface (a UV sphere of about 330k
// triangles, the size of a head's skin isosurface at 1 mm) and nearest-point queries near it.
// Usage: bench_locator; prints Markdown rows for bench/RESULTS.md (best of 3, this thread's CPU time).
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>

#include "nodes/mesh/surface_locator.h"

using namespace mf;
using namespace mf::nodes::mesh;

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

Surface sphere(double r, int rings, int segments) {
  Surface s;
  const double pi = std::acos(-1.0);
  s.points.push_back({0, 0, -r});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = pi * i / rings, phi = 2 * pi * j / segments;
      s.points.push_back({r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi), -r * std::cos(theta)});
    }
  s.points.push_back({0, 0, r});
  const auto top = static_cast<std::int64_t>(s.points.size() - 1);
  auto at = [&](int i, int j) { return static_cast<std::int64_t>(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.triangles.push_back({0, at(1, j + 1), at(1, j)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  for (int j = 0; j < segments; ++j) s.triangles.push_back({top, at(rings - 1, j), at(rings - 1, j + 1)});
  return s;
}

}  // namespace

int main() {
  const Surface s = sphere(90, 286, 572);
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  std::vector<std::array<double, 3>> queries(200000);
  for (auto& q : queries) {
    const double x = g(rng), y = g(rng), z = g(rng), n = std::sqrt(x * x + y * y + z * z), r = 90 + 5 * g(rng);
    q = {r * x / n, r * y / n, r * z / n};
  }
  double build = 1e9, query = 1e9, sum = 0;
  for (int run = 0; run < 3; ++run) {
    double t0 = cpu_seconds();
    const SurfaceLocator locator(s);
    build = std::min(build, cpu_seconds() - t0);
    t0 = cpu_seconds();
    sum = 0;
    for (const auto& q : queries) sum += locator.nearest(q).distance;
    query = std::min(query, cpu_seconds() - t0);
  }
  std::printf("| triangles | build (CPU s) | 200k queries within 5 mm (CPU s) | per query (us) | mean distance (mm) |\n|---|---|---|---|---|\n");
  std::printf("| %zu | %.3f | %.3f | %.2f | %.3f |\n", s.triangles.size(), build, query, 1e6 * query / queries.size(),
              sum / queries.size());
}
