#include "nodes/demo/demo.h"

#include <fstream>

#include "framework/registry.h"
#include "nodes/demo/demo_graph.h"
#include "nodes/image/phantom.h"

namespace mf {

namespace fs = std::filesystem;

namespace {
void write_value(const Registry& registry, const Value& value, const fs::path& path) {
  const FileWriter* w = registry.writer_for(std::string(value.type_name()), path);
  if (!w) throw Error("no writer for " + path.string());
  w->write(value, path);
}
}  // namespace

fs::path prepare_demo(const Registry& registry, const fs::path& dir) {
  fs::create_directories(dir / "inputs");
  const fs::path graph = dir / "demo.yaml";
  write_atomically(graph, ".yaml", [&](const fs::path& tmp) {
    std::ofstream out(tmp);
    out << kDemoGraphYaml;
  });
  // Inputs: the phantom and its deformed copy (same seed, so the deformation is all that differs).
  nodes::image::PhantomParams p;
  p.dims = {48, 56, 52};
  p.spacing_mm = 2.0;
  p.seed = 3;
  const fs::path fixed = dir / "inputs" / kDemoFixedName, moving = dir / "inputs" / kDemoMovingName;
  if (!fs::exists(fixed)) write_value(registry, *nodes::image::phantom_run({}, p, null_context()).image, fixed);
  p.deform_mm = 6.0;
  if (!fs::exists(moving)) write_value(registry, *nodes::image::phantom_run({}, p, null_context()).image, moving);
  return graph;
}

}  // namespace mf
