#include "nodes/io/read_options.h"

#include <charconv>
#include <cmath>

#include "framework/error.h"

namespace mf::nodes::io {

namespace {
double units_to_mm(const std::string& units, const std::filesystem::path& path) {
  if (units == "m") return 1000.0;
  if (units == "cm") return 10.0;
  if (units == "mm") return 1.0;
  if (units == "um") return 0.001;
  throw Error("unknown units '" + units + "' for '" + path.string() + "'", "use one of m, cm, mm, um");
}
}  // namespace

double length_scale(const ReadOptions& options, const std::filesystem::path& path, double file_units_to_mm) {
  double factor = file_units_to_mm;
  for (const auto& [key, value] : options) {
    if (key == "units") {
      factor = units_to_mm(value, path);
    } else if (key != "scale" && key != "allow_outside_data") {
      std::string near = Registry::nearest(key, {"units", "scale", "allow_outside_data"});
      throw Error("unknown read option '" + key + "' for '" + path.string() + "'",
                  near.empty() ? "the options are units (m, cm, mm, um), scale (a factor) and allow_outside_data "
                                 "(true or false)"
                               : "did you mean '" + near + "'?");
    }
  }
  if (auto it = options.find("scale"); it != options.end()) {
    double scale = 0;
    const auto& s = it->second;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), scale);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(scale) || scale <= 0)
      throw Error("read option scale = '" + s + "' for '" + path.string() + "' is not a positive number",
                  "give a factor such as 1000 (metres to millimetres)");
    factor *= scale;
  }
  return factor;
}

bool allow_outside_data(const ReadOptions& options, const std::filesystem::path& path) {
  auto it = options.find("allow_outside_data");
  if (it == options.end() || it->second == "false") return false;
  if (it->second == "true") return true;
  throw Error("read option allow_outside_data = '" + it->second + "' for '" + path.string() + "' is not true or false",
              "write allow_outside_data: true to let the header name data files outside its folder");
}

ReadOptions scale_options(double scale) {
  if (scale == 1.0) return {};
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, scale);
  return {{"scale", std::string(buf, end)}};
}

}  // namespace mf::nodes::io
