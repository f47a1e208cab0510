// The HTML report: one self-contained page (no network, pictures inline) of a run or a cohort. The
// framework draws the graph, the timeline, tables and plots; pictures of values come from previewers
// registered by whoever knows the value's type (the framework knows no images).
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "framework/cache.h"
#include "framework/cohort.h"
#include "framework/registry.h"
#include "framework/run.h"

namespace mf {

/// An RGB picture (rows top to bottom) with optional line overlays in pixel coordinates (e.g. a mesh's
/// cross-section drawn over an image slice) and the physical aspect to show it at.
struct Picture {
  std::string caption;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3
  double aspect = 1.0;            ///< shown height / width relative to pixels (anisotropic voxels)
  std::vector<std::vector<std::pair<double, double>>> lines;  ///< polylines (x, y) in pixels, drawn in one colour
};

/// Draws one value (e.g. an image's three orthogonal mid slices).
using Previewer = std::function<std::vector<Picture>(const Value& value)>;
/// Draws `over` on top of `base` (e.g. a mesh's outlines over an image's slices).
using OverlayPreviewer = std::function<std::vector<Picture>(const Value& base, const Value& over)>;

struct Previews {
  std::map<std::string, Previewer> by_type;                                ///< value type -> previewer
  std::map<std::pair<std::string, std::string>, OverlayPreviewer> overlays;  ///< (base type, over type)
};

struct HtmlOptions {
  const Registry* registry = nullptr;
  const Cache* cache = nullptr;       ///< where the run's values are (pictures are skipped without it)
  const Previews* previews = nullptr;
  std::string dot_exe = "dot";        ///< Graphviz, looked up on PATH; the built-in layout when absent
};

/// PNG bytes of an RGB picture (stored deflate blocks: no compression library needed).
std::string png_bytes(int width, int height, const std::vector<std::uint8_t>& rgb);
std::string base64(const std::string& bytes);

/// Graphviz DOT of a run, built from the report alone (its nodes and their input sources).
std::string report_dot(const RunReport& report);
/// SVG of the graph: Graphviz's layout when `dot` runs, else a plain layered layout.
std::string graph_svg(const RunReport& report, const std::string& dot_exe = "dot");
/// SVG of node start/end times, cache hits marked.
std::string timeline_svg(const RunReport& report);

/// The whole page of a run.
std::string report_html(const RunReport& report, const HtmlOptions& options);
/// The page of a cohort: one row per subject with a thumbnail and its scalars, the statistics, the failures.
std::string cohort_html(const Cohort& cohort, const CohortTable& table, const HtmlOptions& options);

}  // namespace mf
