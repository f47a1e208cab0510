// framework/cache.cpp under several writer processes at once: entries appear by atomic rename, readers
// read one file by its descriptor, and no lock is held across a run.
#include "cohort_fixtures.h"

namespace mf::test {

TEST_CASE("several processes writing one cache at once all succeed and leave it verifiably intact", "[cohort][cache]") {
  TempDir dir;
  // Shared work (the phantom, its stats) and per-process work (the smoothing), twice each, so that two
  // processes race to store the very same keys.
  auto g = write_yaml(dir, "g.yaml",
                      "morphflow: 1\n"
                      "nodes:\n"
                      "  p: {type: image.phantom, params: {dims: [48, 48, 48], seed: 9, deform_mm: 2}}\n"
                      "  ps: {type: image.stats, in: {image: p.image}}\n"
                      "  s: {type: image.smooth, in: {image: p.image}, params: {sigma_mm: 1}}\n"
                      "  d: {type: image.arith, in: {a: p.image, b: s.smoothed}, params: {op: abs_diff}}\n"
                      "  st: {type: image.stats, in: {image: d.result}}\n"
                      "outputs:\n"
                      "  d: {from: d.result, path: out.mfv}\n");
  const auto cache = (dir / "cache").string();
  const int kWriters = 6;
  std::vector<pid_t> writers;
  for (int i = 0; i < kWriters; ++i) {
    const auto tag = "w" + std::to_string(i);
    writers.push_back(spawn({MF_MORPHFLOW_EXE, "run", g.string(), "--cache", cache, "--quiet", "--threads", "1", "--set",
                             "s.sigma_mm=" + std::to_string(1 + i % 3), "--output", "d=" + (dir / (tag + ".mfv")).string(),
                             "--report", (dir / (tag + ".json")).string()},
                            dir / (tag + ".out"), dir / (tag + ".err")));
  }
  // Readers meanwhile: verify reads every entry whole and must find none damaged.
  for (int k = 0; k < 3; ++k) {
    auto v = run_morphflow(dir, {"cache", "verify", "--cache", cache}, {}, "verify" + std::to_string(k));
    INFO(v.out << v.err);
    CHECK(v.exit_code == 0);
  }
  for (int i = 0; i < kWriters; ++i) {
    INFO("writer " << i << ": " << read_file(dir / ("w" + std::to_string(i) + ".err")));
    CHECK(wait_exit(writers[i]) == 0);
  }
  auto v = run_morphflow(dir, {"cache", "verify", "--cache", cache}, {}, "verify");
  CHECK(v.exit_code == 0);
  CHECK(v.out == "all entries intact\n");
  CHECK(temp_files_under(dir / "cache").empty());
  // Same params, same output, whichever process computed or loaded it.
  for (int i = 0; i < 3; ++i)
    CHECK(read_file(dir / ("w" + std::to_string(i) + ".mfv")) == read_file(dir / ("w" + std::to_string(i + 3) + ".mfv")));
  // 2 shared entries (p, ps) + 3 per sigma (s, d, st).
  CHECK(cache_entry_count(dir / "cache") == 2 + 3 * 3);
}

TEST_CASE("a local cohort with as many jobs as subjects shares the cache safely", "[cohort][cache]") {
  TempDir dir;
  const auto manifest = four_subjects(dir);
  write_phantom(dir / "data/m3.nii.gz", 3);
  auto r = run_morphflow(dir, {"cohort", "run", two_images_graph().string(), manifest.string(), "--out", (dir / "out").string(),
                               "--cache", (dir / "cache").string(), "--jobs", "4", "--threads", "4"});
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  auto v = run_morphflow(dir, {"cache", "verify", "--cache", (dir / "cache").string()}, {}, "verify");
  CHECK(v.out == "all entries intact\n");
  CHECK(temp_files_under(dir / "cache").empty());
}

}  // namespace mf::test
