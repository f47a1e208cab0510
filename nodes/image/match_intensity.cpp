#include "nodes/image/match_intensity.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "framework/context.h"

namespace mf::nodes::image {

double otsu_threshold(const std::vector<float>& values) {
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  const double lo = *mn, hi = *mx;
  if (!(hi > lo)) return lo;
  constexpr int kBins = 256;
  std::vector<double> hist(kBins, 0);
  for (float v : values) hist[std::min(kBins - 1, static_cast<int>((v - lo) / (hi - lo) * kBins))] += 1;
  const double total = static_cast<double>(values.size());
  double sum_all = 0;
  for (int b = 0; b < kBins; ++b) sum_all += b * hist[b];
  double w0 = 0, sum0 = 0, best = -1;
  int best_bin = 0;
  for (int b = 0; b < kBins - 1; ++b) {
    w0 += hist[b];
    sum0 += b * hist[b];
    const double w1 = total - w0;
    if (w0 == 0 || w1 == 0) continue;
    const double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) best = between, best_bin = b;
  }
  return lo + (best_bin + 1) * (hi - lo) / kBins;
}

namespace {

// The image's foreground intensities (in no order): inside the mask, or above Otsu's threshold.
std::vector<float> foreground(const Image& img, const Image* mask, const char* which) {
  std::vector<float> fg;
  if (mask) {
    if (!mask->grid.same_geometry(img.grid, 1e-4))
      throw Error(std::string(which) + "_mask (" + mask->grid.describe() + ") is not on the " + which + " image's grid (" +
                      img.grid.describe() + ")",
                  "resample the mask onto its image's grid");
    for (std::size_t v = 0; v < img.data.size(); ++v)
      if (mask->data[v] > 0.5f) fg.push_back(img.data[v]);
  } else {
    const double t = otsu_threshold(img.data);
    for (float v : img.data)
      if (v > t) fg.push_back(v);
  }
  if (fg.size() < 100)
    throw Error(std::string("the ") + which + " image's foreground has " + std::to_string(fg.size()) + " voxels",
                std::string("give a ") + which + "_mask, or check that the image has contrast");
  return fg;
}

// The percentiles of `values` (linear between ranks), exactly as from the sorted values, but by selecting
// only the ranks needed (a sort of a head's ~10^7 foreground voxels took most of this node's time).
std::vector<double> percentiles_of(std::vector<float> values, const std::vector<double>& pcts) {
  const std::size_t n = values.size();
  std::vector<std::size_t> ranks;
  for (double pct : pcts) {
    const auto i = static_cast<std::size_t>(pct / 100 * static_cast<double>(n - 1));
    ranks.push_back(i);
    if (i + 1 < n) ranks.push_back(i + 1);
  }
  std::sort(ranks.begin(), ranks.end());
  ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
  std::map<std::size_t, float> sorted_at;
  std::size_t begin = 0;  // everything before `begin` is placed: no larger than what follows
  for (std::size_t r : ranks) {
    std::nth_element(values.begin() + static_cast<std::ptrdiff_t>(begin), values.begin() + static_cast<std::ptrdiff_t>(r), values.end());
    sorted_at[r] = values[r];
    begin = r + 1;
  }
  auto sorted = [&](std::size_t r) { return sorted_at.at(r); };
  std::vector<double> out;
  for (double pct : pcts) {
    const double pos = pct / 100 * static_cast<double>(n - 1);
    const auto i = static_cast<std::size_t>(pos);
    const double f = pos - static_cast<double>(i);
    out.push_back(i + 1 < n ? sorted(i) * (1 - f) + sorted(i + 1) * f : sorted(i));
  }
  return out;
}

}  // namespace

MatchIntensityOut match_intensity_run(const MatchIntensityIn& in, const MatchIntensityParams& p, const Context&) {
  // The two images' landmarks are independent serial passes (Otsu, selection): one per thread.
  std::vector<double> from, to;
  parallel_invoke([&] { from = percentiles_of(foreground(*in.moving, in.moving_mask.get(), "moving"), p.percentiles); },
                  [&] { to = percentiles_of(foreground(*in.fixed, in.fixed_mask.get(), "fixed"), p.percentiles); });
  auto landmarks = std::make_shared<Scalars>();
  for (std::size_t i = 0; i < p.percentiles.size(); ++i)
    landmarks->set("moving_p" + std::to_string(static_cast<int>(p.percentiles[i])), from[i], "intensity")
        .set("fixed_p" + std::to_string(static_cast<int>(p.percentiles[i])), to[i], "intensity");
  for (std::size_t i = 1; i < from.size(); ++i)
    if (!(from[i] > from[i - 1]))
      throw Error("the moving image's foreground has the same intensity at percentiles " + std::to_string(p.percentiles[i - 1]) +
                      " and " + std::to_string(p.percentiles[i]),
                  "the moving image has too little contrast for matching; use fewer percentiles or skip this node");
  auto out = std::make_shared<Image>(in.moving->grid);
  // Piecewise linear through the landmarks; below the first and above the last, the end segments extended.
  const std::size_t n = from.size();
  parallel_for(0, static_cast<std::int64_t>(out->data.size()), 1 << 16, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t v = lo; v < hi; ++v) {
      const double x = in.moving->data[v];
      const std::size_t seg =
          std::clamp<std::size_t>(static_cast<std::size_t>(std::upper_bound(from.begin(), from.end(), x) - from.begin()), 1, n - 1);
      const double t = (x - from[seg - 1]) / (from[seg] - from[seg - 1]);
      out->data[v] = static_cast<float>(to[seg - 1] + t * (to[seg] - to[seg - 1]));
    }
  });
  return {out, landmarks};
}

NodeType match_intensity_node() {
  return NodeSpec<MatchIntensityIn, MatchIntensityOut, MatchIntensityParams>("image.match_intensity", 1)
      .doc("Maps the moving image's intensities onto the fixed image's, piecewise linearly between percentiles "
           "of their foregrounds (masks, or Otsu's threshold), so SAD/SSD compare two scanners' images.")
      .input("moving", &MatchIntensityIn::moving, "image whose intensities are mapped")
      .input("fixed", &MatchIntensityIn::fixed, "image whose intensity scale is the target")
      .optional_input("moving_mask", &MatchIntensityIn::moving_mask, "moving foreground (default: above Otsu)")
      .optional_input("fixed_mask", &MatchIntensityIn::fixed_mask, "fixed foreground (default: above Otsu)")
      .output("matched", &MatchIntensityOut::matched, "the moving image on the fixed image's intensity scale")
      .output("landmarks", &MatchIntensityOut::landmarks, "the percentile intensities of both images")
      .param("percentiles", &MatchIntensityParams::percentiles, "%", in_range(0.0, 100.0),
             "landmark percentiles of the foregrounds, increasing")
      .check([](const MatchIntensityParams& p) -> std::pair<std::string, std::string> {
        if (p.percentiles.size() < 2) return {"percentiles needs at least 2 values", "e.g. [2, 50, 98]"};
        for (std::size_t i = 1; i < p.percentiles.size(); ++i)
          if (!(p.percentiles[i] > p.percentiles[i - 1]))
            return {"percentiles must increase", "sort them and drop repeats"};
        return {"", ""};
      })
      .run(&match_intensity_run);
}

}  // namespace mf::nodes::image
