// The YAML graph loader under libFuzzer: parse, expand and validate a graph file with the built-in
// registry. Rejections (GraphError with its diagnostics, mf::Error) are expected; nothing runs. The
// scratch folder also holds an image file and a subgraph that the seeds name, so that inputs resolve and
// subgraph nodes are expanded (loading checks that input files exist but does not read them).
#include <cstddef>
#include <cstdint>

#include "framework/error.h"
#include "framework/graph.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

constexpr const char* kSubgraph = R"(morphflow: 1
inputs:
  image: {type: image}
nodes:
  smooth: {type: image.smooth, in: {image: image}, params: {sigma_mm: 1}}
  stats:  {type: image.stats, in: {image: smooth.smoothed}}
outputs:
  smoothed: smooth.smoothed
  stats:    stats.stats
)";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mf::fuzz::init();
  mf::fuzz::write_input("image.nii.gz", "");
  mf::fuzz::write_input("sub.yaml", kSubgraph);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = mf::fuzz::write_input("graph.yaml", {reinterpret_cast<const char*>(data), size});
  try {
    mf::load_pipeline(mf::fuzz::registry(), path);
  } catch (const mf::GraphError&) {
  } catch (const mf::Error&) {
  }
  return 0;
}
