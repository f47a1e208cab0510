// Framework benchmark: hashing throughput, cache store/load of a 256^3 float volume, no-change rerun time
// of a 20-node graph. Usage: bench_framework [WORKDIR]; prints Markdown rows for bench/RESULTS.md.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/register_all.h"
#include "nodes/types/image.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

int main(int argc, char** argv) {
  fs::path work = argc > 1 ? fs::path(argv[1]) : fs::temp_directory_path() / "morphflow-bench";
  fs::remove_all(work);
  fs::create_directories(work);
  mf::Registry reg;
  mf::register_builtin(reg);

  // 1. Hashing: digest of a 256^3 float volume (64 MiB), best of 5.
  mf::Grid g;
  g.dims = {256, 256, 256};
  auto img = std::make_shared<mf::Image>(g);
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(100.0f, 20.0f);
  for (auto& v : img->data) v = noise(rng);
  const double bytes = static_cast<double>(img->data.size() * sizeof(float));
  double best_hash = 1e9;
  for (int r = 0; r < 5; ++r) {
    auto t0 = Clock::now();
    volatile auto d = img->digest().lo;
    (void)d;
    best_hash = std::min(best_hash, seconds_since(t0));
  }
  std::printf("| hashing (XXH3-128, image digest of 256^3 float32, best of 5) | %.2f GB/s |\n", bytes / best_hash / 1e9);

  // 2. Cache store and load of the same volume (zstd level 1 + checksum + atomic rename), best of 3.
  mf::Cache cache(work / "cache");
  double best_store = 1e9, best_load = 1e9;
  for (int r = 0; r < 3; ++r) {
    mf::Hasher h;
    h.str("bench").i64(r);
    auto key = h.finish();
    auto t0 = Clock::now();
    auto entry = cache.store(key, "bench", 1, {"image"}, {img}, {img->digest()});
    best_store = std::min(best_store, seconds_since(t0));
    t0 = Clock::now();
    auto loaded = cache.load(reg, *cache.lookup(key), 0);
    best_load = std::min(best_load, seconds_since(t0));
    if (loaded->digest() != img->digest()) {
      std::fprintf(stderr, "round trip changed the volume\n");
      return 1;
    }
  }
  std::printf("| cache store, 256^3 float32 noise volume (64 MiB), best of 3 | %.3f s |\n", best_store);
  std::printf("| cache load (read + checksum + decompress + decode), best of 3 | %.3f s |\n", best_load);

  // 3. No-change rerun of a 20-node graph on a 128^3 phantom.
  std::ofstream(work / "g20.yaml") << R"(morphflow: 1
nodes:
  ph: {type: image.phantom, params: {dims: [128, 128, 128], spacing_mm: 1.5}}
  s1: {type: image.smooth, in: {image: ph.image}, params: {sigma_mm: 1}}
  s2: {type: image.smooth, in: {image: ph.image}, params: {sigma_mm: 2}}
  s3: {type: image.smooth, in: {image: ph.image}, params: {sigma_mm: 3}}
  s4: {type: image.smooth, in: {image: s1.smoothed}, params: {sigma_mm: 1}}
  s5: {type: image.smooth, in: {image: s2.smoothed}, params: {sigma_mm: 1}}
  d1: {type: image.arith, in: {a: s1.smoothed, b: s2.smoothed}, params: {op: abs_diff}}
  d2: {type: image.arith, in: {a: s2.smoothed, b: s3.smoothed}, params: {op: abs_diff}}
  d3: {type: image.arith, in: {a: s4.smoothed, b: s5.smoothed}, params: {op: subtract}}
  d4: {type: image.arith, in: {a: d1.result, b: d2.result}, params: {op: add}}
  d5: {type: image.arith, in: {a: d3.result}, params: {op: multiply, constant: 2}}
  t1: {type: image.stats, in: {image: s1.smoothed}}
  t2: {type: image.stats, in: {image: s2.smoothed}}
  t3: {type: image.stats, in: {image: s3.smoothed}}
  t4: {type: image.stats, in: {image: s4.smoothed}}
  t5: {type: image.stats, in: {image: s5.smoothed}}
  t6: {type: image.stats, in: {image: d1.result}}
  t7: {type: image.stats, in: {image: d2.result}}
  t8: {type: image.stats, in: {image: d4.result}}
  t9: {type: image.stats, in: {image: d5.result}}
outputs:
  d4: {from: d4.result, path: out/d4.mfv}
  d5: {from: d5.result, path: out/d5.mfv}
)";
  auto pipe = mf::load_pipeline(reg, work / "g20.yaml");
  mf::RunOptions opt;
  auto t0 = Clock::now();
  auto first = mf::run_pipeline(reg, pipe, cache, opt);
  double cold = seconds_since(t0);
  double best_rerun = 1e9;
  for (int r = 0; r < 5; ++r) {
    t0 = Clock::now();
    auto again = mf::run_pipeline(reg, mf::load_pipeline(reg, work / "g20.yaml"), cache, opt);
    best_rerun = std::min(best_rerun, seconds_since(t0));
    for (const auto& n : again.nodes)
      if (n.status != mf::NodeStatus::Cached) {
        std::fprintf(stderr, "node %s was not cached on rerun\n", n.id.c_str());
        return 1;
      }
  }
  std::printf("| 20-node graph on a 128^3 phantom: first run | %.3f s |\n", cold);
  std::printf("| same graph, nothing changed: load + validate + rerun, best of 5 | %.4f s |\n", best_rerun);
  (void)first;
  fs::remove_all(work);
  return 0;
}
