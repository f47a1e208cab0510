#include "protocol.h"

#include <sstream>
#include <stdexcept>

#include "framework/registry.h"
#include "nodes/denoise/optimise_parameters.h"
#include "nodes/denoise/rician.h"
#include "nodes/eval/similarity.h"
#include "nodes/register_all.h"

namespace mf::bench {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> out;
  for (const auto& s : split(text)) out.push_back(std::stod(s));
  return out;
}

Image load_image(const std::string& spec) {
  if (spec.rfind("raw:", 0) == 0) {
    const auto second = spec.find(':', 4);
    const auto dims = parse_list(spec.substr(4, second - 4));
    const std::string path = spec.substr(second + 1);
    Grid g;
    for (int a = 0; a < 3; ++a) g.dims[a] = static_cast<std::int64_t>(dims.at(a));
    Image img(g);
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f || std::fread(img.data.data(), sizeof(float), img.data.size(), f) != img.data.size())
      throw std::runtime_error("cannot read " + std::to_string(img.data.size()) + " floats from " + path);
    std::fclose(f);
    return img;
  }
  Registry registry;
  register_builtin(registry);
  const FileReader* reader = registry.reader_for(Image::kTypeName, spec);
  if (!reader) throw std::runtime_error("no image reader for " + spec);
  return *std::dynamic_pointer_cast<const Image>(reader->read(spec, {}));
}

std::vector<Case> make_cases(const Image& truth, const std::vector<std::string>& names) {
  std::vector<Case> cases;
  for (const auto& n : names) {
    if (n == "2d") cases.push_back({n, nodes::denoise::optimisation_region(truth, "axial_slice", -1, 0)});
    else if (n == "3d") cases.push_back({n, truth});
    else throw std::runtime_error("unknown case " + n + " (2d or 3d)");
  }
  return cases;
}

Image noisy_image(const Image& truth, double sigma) {
  return nodes::denoise::add_rician_noise(truth, sigma, 1000 + static_cast<std::uint64_t>(sigma * 10));
}

Metrics measure(const Image& image, const Image& reference) {
  std::vector<std::uint8_t> mask(reference.data.size());
  for (std::size_t v = 0; v < mask.size(); ++v) mask[v] = reference.data[v] > 10;
  const auto all = nodes::eval::image_similarity(image, reference, nullptr, 255.0);
  const auto in = nodes::eval::image_similarity(image, reference, &mask, 255.0);
  return {all.mse, in.mse, all.ssim, all.qilv};
}

}  // namespace mf::bench
