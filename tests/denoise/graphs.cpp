// The shipped denoising graphs, loaded and run through the framework on small generated images.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include "framework/cache.h"
#include "framework/graph.h"
#include "framework/registry.h"
#include "framework/run.h"
#include "nodes/denoise/rician.h"
#include "nodes/register_all.h"
#include "phantoms.h"

using namespace mf;
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path root;
  Scratch() {
    std::string pattern = (fs::temp_directory_path() / "morphflow-denoise-XXXXXX").string();
    REQUIRE(::mkdtemp(pattern.data()));
    root = pattern;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

const Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // lives for the whole test run (its native readers refer to it)
    register_builtin(*reg);
    return reg;
  }();
  return *r;
}

void write_image(const Image& img, const fs::path& path) {
  registry().writer_for(Image::kTypeName, path)->write(img, path);
}

Image read_image(const fs::path& path) {
  return *std::dynamic_pointer_cast<const Image>(registry().reader_for(Image::kTypeName, path)->read(path, {}));
}

std::string failures(const RunReport& r) {
  std::string s;
  for (const auto& n : r.nodes)
    if (n.status == NodeStatus::Failed) s += n.id + ": " + n.error + " (" + n.help + ")\n";
  return s;
}

}  // namespace

TEST_CASE("graphs/mr_denoise.yaml runs unchanged on a generated noisy slice and denoises it", "[graphs]") {
  Scratch tmp;
  const Image clean = test::class_phantom(64, false, 60, 120, 200);
  write_image(nodes::denoise::add_rician_noise(clean, 12, 5), tmp.root / "noisy.mfv");
  Overrides o;
  o.inputs["noisy"] = (tmp.root / "noisy.mfv").string();
  o.outputs["denoised"] = (tmp.root / "denoised.mfv").string();
  const Pipeline p = load_pipeline(registry(), fs::path(MF_SOURCE_DIR) / "graphs/mr_denoise.yaml", o);
  const Cache cache(tmp.root / "cache");
  const RunReport r = run_pipeline(registry(), p, cache, {});
  INFO(failures(r));
  REQUIRE(r.ok());
  const Image out = read_image(tmp.root / "denoised.mfv");
  const Image noisy = read_image(tmp.root / "noisy.mfv");
  CHECK(test::mse(out, clean) < 0.25 * test::mse(noisy, clean));
  bool reported = false, decided = false;
  for (const auto& n : r.nodes)
    for (const auto& num : n.numbers) {
      reported |= num.name == "params.lambda0";
      decided |= num.name == "params.sure_median";  // sigma 12 > 5: the median was decided on the image
    }
  CHECK(reported);
  CHECK(decided);
}

TEST_CASE("swapping denoisers in the ablation graph reuses the cached synthetic noisy image", "[graphs]") {
  Scratch tmp;
  write_image(test::class_phantom(48, false, 60, 120, 200), tmp.root / "truth.mfv");
  Overrides o;
  o.inputs["truth"] = (tmp.root / "truth.mfv").string();
  const Pipeline p = load_pipeline(registry(), fs::path(MF_SOURCE_DIR) / "graphs/ablation/denoise_compare.yaml", o);
  REQUIRE(p.variants.size() == 8);  // base (AADM) + 7
  const Cache cache(tmp.root / "cache");
  const RunReport first = run_pipeline(registry(), p, cache, {});
  INFO(failures(first));
  REQUIRE(first.ok());
  // One synthetic noisy image serves every variant: one instance, run once.
  int noisy_runs = 0, scores = 0;
  for (const auto& n : first.nodes) {
    if (n.type == "denoise.synthetic_model" && n.id == "noisy") {
      ++noisy_runs;
      CHECK(n.status == NodeStatus::Ran);
      CHECK(n.variants.size() == 8);
    }
    scores += n.type == "eval.image_similarity";
  }
  CHECK(noisy_runs == 1);
  CHECK(scores == 8);
  // A second run finds everything in the cache.
  const RunReport second = run_pipeline(registry(), p, cache, {});
  for (const auto& n : second.nodes) CHECK(n.status == NodeStatus::Cached);
}
