// The built-in demo: writes graphs/demo.yaml (compiled in) and its generated inputs into a folder.
#pragma once
#include <filesystem>

namespace mf {
class Registry;
/// Writes DIR/demo.yaml and DIR/inputs/* (phantom and deformed phantom, made here, no download);
/// existing inputs are regenerated only when missing. Returns the graph path.
std::filesystem::path prepare_demo(const Registry& registry, const std::filesystem::path& dir);
}  // namespace mf
