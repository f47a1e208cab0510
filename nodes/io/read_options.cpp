#include "nodes/io/read_options.h"

#include <algorithm>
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

double length_scale(const ReadOptions& options, const std::filesystem::path& path, double file_units_to_mm,
                    const std::vector<std::string>& more_keys) {
  double factor = file_units_to_mm;
  for (const auto& [key, value] : options) {
    if (key == "units") {
      factor = units_to_mm(value, path);
    } else if (key != "scale" && std::find(more_keys.begin(), more_keys.end(), key) == more_keys.end()) {
      std::vector<std::string> keys = {"units", "scale"};
      keys.insert(keys.end(), more_keys.begin(), more_keys.end());
      std::string list = "units (m, cm, mm, um)" + std::string(more_keys.empty() ? " and " : ", ") + "scale (a factor)";
      for (std::size_t i = 0; i < more_keys.size(); ++i) list += (i + 1 == more_keys.size() ? " and " : ", ") + more_keys[i];
      std::string near = Registry::nearest(key, keys);
      throw Error("unknown read option '" + key + "' for '" + path.string() + "'",
                  near.empty() ? "the options are " + list : "did you mean '" + near + "'?");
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

namespace {

// A true/false option, false when absent.
bool bool_option(const ReadOptions& options, const std::string& key, const std::filesystem::path& path, const std::string& help) {
  auto it = options.find(key);
  if (it == options.end() || it->second == "false") return false;
  if (it->second == "true") return true;
  throw Error("read option " + key + " = '" + it->second + "' for '" + path.string() + "' is neither true nor false", help);
}

}  // namespace

bool allow_empty(const ReadOptions& options, const std::filesystem::path& path) {
  return bool_option(options, "allow_empty", path, "write allow_empty: true to accept a mesh without nodes or elements");
}

bool allow_outside_data(const ReadOptions& options, const std::filesystem::path& path) {
  return bool_option(options, "allow_outside_data", path,
                     "write allow_outside_data: true to let the header name data files outside its folder");
}

ReadOptions scale_options(double scale) {
  if (scale == 1.0) return {};
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, scale);
  return {{"scale", std::string(buf, end)}};
}

}  // namespace mf::nodes::io
