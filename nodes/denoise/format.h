// Numbers in the denoise nodes' errors and log lines, written one way.
#pragma once
#include <cstdio>
#include <string>

namespace mf::nodes::denoise {

/// `v` with `digits` significant digits, as printf's %g: "0.3", "12.35", "1.25e+04".
inline std::string fmt(double v, int digits = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace mf::nodes::denoise
