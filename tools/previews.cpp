#include "tools/previews.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "nodes/types/image.h"
#include "nodes/types/mesh.h"

namespace mf {

namespace {

// Faces of each volume cell type, as VTK orders the cell's points.
const std::vector<std::vector<int>>& faces_of(CellType t) {
  static const std::vector<std::vector<int>> hex{{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  static const std::vector<std::vector<int>> tet{{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  static const std::vector<std::vector<int>> wedge{{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}};
  static const std::vector<std::vector<int>> tri{{0, 1, 2}}, quad{{0, 1, 2, 3}}, none;
  switch (t) {
    case CellType::Hexahedron: return hex;
    case CellType::Tetra: return tet;
    case CellType::Wedge: return wedge;
    case CellType::Triangle: return tri;
    case CellType::Quad: return quad;
  }
  return none;
}

// The boundary: faces of volume cells that no other cell shares (surface cells count as boundary).
std::vector<std::vector<std::int64_t>> boundary_faces(const Mesh& m) {
  std::map<std::vector<std::int64_t>, std::pair<int, std::vector<std::int64_t>>> seen;
  for (std::size_t c = 0; c < m.cell_count(); ++c) {
    const auto* nodes = &m.connectivity[m.offsets[c]];
    for (const auto& f : faces_of(m.cell_types[c])) {
      std::vector<std::int64_t> face;
      for (int k : f) face.push_back(nodes[k]);
      auto key = face;
      std::sort(key.begin(), key.end());
      auto& e = seen[key];
      ++e.first;
      e.second = face;
    }
  }
  std::vector<std::vector<std::int64_t>> out;
  for (const auto& [key, e] : seen)
    if (e.first == 1) out.push_back(e.second);
  return out;
}

}  // namespace

std::vector<Picture> mid_slices(const std::vector<float>& v, const std::array<std::int64_t, 3>& d,
                                const std::array<double, 3>& sp, const std::string& what) {
  if (v.empty()) return {};
  // Window on a subsample's 1st and 99th percentiles (robust to a few bright voxels).
  std::vector<float> sample;
  const std::size_t step = std::max<std::size_t>(1, v.size() / 200000);
  for (std::size_t i = 0; i < v.size(); i += step)
    if (std::isfinite(v[i])) sample.push_back(v[i]);
  float lo = 0, hi = 1;
  if (!sample.empty()) {
    auto at = [&](double q) {
      auto it = sample.begin() + static_cast<std::ptrdiff_t>(q * (sample.size() - 1));
      std::nth_element(sample.begin(), it, sample.end());
      return *it;
    };
    lo = at(0.01);
    hi = at(0.99);
    if (hi <= lo) hi = lo + 1;
  }
  auto grey = [&](float x) {
    const float t = std::isfinite(x) ? (x - lo) / (hi - lo) : 0.0f;
    return static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(t, 0.0f, 1.0f)));
  };
  auto at = [&](std::int64_t i, std::int64_t j, std::int64_t k) { return v[i + d[0] * (j + d[1] * k)]; };
  // (width axis, height axis, fixed axis); rows run from the top, i.e. from the high end of the height axis.
  struct View {
    const char* name;
    int a, b, c;
  };
  const View views[] = {{"axial", 0, 1, 2}, {"coronal", 0, 2, 1}, {"sagittal", 1, 2, 0}};
  std::vector<Picture> out;
  for (const auto& view : views) {
    if (d[view.a] < 2 || d[view.b] < 2) continue;  // a 2D image has one view
    Picture p;
    const std::int64_t mid = d[view.c] / 2;
    p.caption = what + " " + view.name + " " + "ijk"[view.c] + "=" + std::to_string(mid);
    p.width = static_cast<int>(d[view.a]);
    p.height = static_cast<int>(d[view.b]);
    p.aspect = sp[view.b] / sp[view.a];
    p.rgb.resize(static_cast<std::size_t>(p.width) * p.height * 3);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        std::array<std::int64_t, 3> ijk{};
        ijk[view.a] = x;
        ijk[view.b] = p.height - 1 - y;
        ijk[view.c] = mid;
        const auto g = grey(at(ijk[0], ijk[1], ijk[2]));
        const std::size_t o = 3 * (static_cast<std::size_t>(y) * p.width + x);
        p.rgb[o] = p.rgb[o + 1] = p.rgb[o + 2] = g;
      }
    out.push_back(std::move(p));
  }
  return out;
}

Previews builtin_previews() {
  Previews p;
  p.by_type["image"] = [](const Value& value) {
    const auto& img = dynamic_cast<const Image&>(value);
    return mid_slices(img.data, img.grid.dims, img.grid.spacing, "image");
  };
  p.by_type["field"] = [](const Value& value) {
    const auto& f = dynamic_cast<const Field&>(value);
    std::vector<float> mag(f.data.size() / 3);
    for (std::size_t i = 0; i < mag.size(); ++i)
      mag[i] = std::sqrt(f.data[3 * i] * f.data[3 * i] + f.data[3 * i + 1] * f.data[3 * i + 1] + f.data[3 * i + 2] * f.data[3 * i + 2]);
    return mid_slices(mag, f.grid.dims, f.grid.spacing, "|u| (mm)");
  };
  // The check users do by hand in ParaView: the mesh's boundary cut by each mid plane, over the slice.
  p.overlays[{"image", "mesh"}] = [](const Value& base, const Value& over) {
    const auto& img = dynamic_cast<const Image&>(base);
    const auto& mesh = dynamic_cast<const Mesh&>(over);
    auto pics = mid_slices(img.data, img.grid.dims, img.grid.spacing, "image");
    std::vector<std::array<double, 3>> ijk(mesh.points.size());
    for (std::size_t i = 0; i < ijk.size(); ++i) ijk[i] = img.grid.to_index(mesh.points[i]);
    const auto faces = boundary_faces(mesh);
    const int views[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}};
    std::size_t next = 0;
    for (const auto& view : views) {
      const auto& d = img.grid.dims;
      if (d[view[0]] < 2 || d[view[1]] < 2 || next >= pics.size()) continue;
      auto& pic = pics[next++];
      pic.caption += " + mesh outline";
      const double plane = static_cast<double>(d[view[2]] / 2);
      // Each face polygon crossing the plane gives one segment between its two edge crossings.
      for (const auto& f : faces) {
        std::vector<std::pair<double, double>> cut;
        for (std::size_t e = 0; e < f.size(); ++e) {
          const auto& p0 = ijk[f[e]];
          const auto& p1 = ijk[f[(e + 1) % f.size()]];
          const double s0 = p0[view[2]] - plane, s1 = p1[view[2]] - plane;
          if ((s0 < 0) == (s1 < 0) || s0 == s1) continue;
          const double t = s0 / (s0 - s1);
          const double a = p0[view[0]] + t * (p1[view[0]] - p0[view[0]]);
          const double b = p0[view[1]] + t * (p1[view[1]] - p0[view[1]]);
          // Pixel centres: voxel x sits at pixel x + 0.5; rows run from the top.
          cut.push_back({a + 0.5, pic.height - 0.5 - b});
        }
        if (cut.size() >= 2) pic.lines.push_back({cut[0], cut[1]});
      }
    }
    return pics;
  };
  return p;
}

}  // namespace mf
