#include "nodes/register/labels.h"

namespace mf::nodes::registration {

std::vector<std::array<float, 3>> axis_labels(const Grid& lattice, int n, const std::array<double, 3>& range_mm) {
  std::vector<std::array<float, 3>> labels{{0, 0, 0}};
  for (int a = 0; a < 3; ++a) {
    if (lattice.dims[a] == 1) continue;
    for (int sign : {1, -1})
      for (int k = 1; k <= n; ++k) {
        const double len = sign * range_mm[a] * k / n;
        labels.push_back({static_cast<float>(lattice.direction[a] * len), static_cast<float>(lattice.direction[3 + a] * len),
                          static_cast<float>(lattice.direction[6 + a] * len)});
      }
  }
  return labels;
}

}  // namespace mf::nodes::registration
