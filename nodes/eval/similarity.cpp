#include "nodes/eval/similarity.h"

#include <algorithm>
#include <cmath>

#include "framework/error.h"
#include "nodes/image/gaussian.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::eval {

namespace {

using image::ordered_sums;

Image windowed(const Image& in, double sigma_vox) {
  return gaussian_blur(in, {sigma_vox * in.grid.spacing[0], sigma_vox * in.grid.spacing[1], sigma_vox * in.grid.spacing[2]});
}

Image product(const Image& a, const Image& b) {
  Image p(a.grid);
  for (std::size_t v = 0; v < p.data.size(); ++v) p.data[v] = a.data[v] * b.data[v];
  return p;
}

}  // namespace

Similarity image_similarity(const Image& image, const Image& reference, const std::vector<std::uint8_t>* mask,
                            double peak, double window_sigma_vox) {
  require_same_grid(image.grid, reference.grid, "input 'image'", "input 'reference'");
  const auto n = static_cast<std::int64_t>(image.data.size());
  auto in_mask = [&](std::int64_t v) { return !mask || (*mask)[v] != 0; };

  const Image ma = windowed(image, window_sigma_vox), mb = windowed(reference, window_sigma_vox);
  const Image saa = windowed(product(image, image), window_sigma_vox);
  const Image sbb = windowed(product(reference, reference), window_sigma_vox);
  const Image sab = windowed(product(image, reference), window_sigma_vox);
  const double c1 = (0.01 * peak) * (0.01 * peak), c2 = (0.03 * peak) * (0.03 * peak);

  // Pass 1: squared error, SSIM map, local variances' first moments.
  enum { kCount, kSe, kSsim, kVa, kVb, kN1 };
  const auto s1 = ordered_sums(n, 1 << 14, kN1, [&](std::int64_t lo, std::int64_t hi, double* out) {
    for (std::int64_t v = lo; v < hi; ++v) {
      if (!in_mask(v)) continue;
      const double d = static_cast<double>(image.data[v]) - reference.data[v];
      const double mua = ma.data[v], mub = mb.data[v];
      const double va = std::max(0.0, saa.data[v] - mua * mua), vb = std::max(0.0, sbb.data[v] - mub * mub);
      const double cov = sab.data[v] - mua * mub;
      out[kCount] += 1;
      out[kSe] += d * d;
      out[kSsim] += ((2 * mua * mub + c1) * (2 * cov + c2)) / ((mua * mua + mub * mub + c1) * (va + vb + c2));
      out[kVa] += va;
      out[kVb] += vb;
    }
  });
  Similarity r;
  r.voxels = static_cast<std::int64_t>(s1[kCount]);
  if (r.voxels == 0)
    throw Error("the comparison mask selects no voxel", "lower mask_threshold or connect a mask with voxels above 0.5");
  const double count = s1[kCount];
  r.mse = s1[kSe] / count;
  r.psnr = r.mse > 0 ? std::min(kPsnrCap, 10.0 * std::log10(peak * peak / r.mse)) : kPsnrCap;
  r.ssim = s1[kSsim] / count;
  const double mva = s1[kVa] / count, mvb = s1[kVb] / count;
  // Pass 2: spread and covariance of the local-variance maps.
  const auto s2 = ordered_sums(n, 1 << 14, 3, [&](std::int64_t lo, std::int64_t hi, double* out) {
    for (std::int64_t v = lo; v < hi; ++v) {
      if (!in_mask(v)) continue;
      const double mua = ma.data[v], mub = mb.data[v];
      const double da = std::max(0.0, saa.data[v] - mua * mua) - mva, db = std::max(0.0, sbb.data[v] - mub * mub) - mvb;
      out[0] += da * da;
      out[1] += db * db;
      out[2] += da * db;
    }
  });
  const double sa = std::sqrt(s2[0] / count), sb = std::sqrt(s2[1] / count), sab_v = s2[2] / count;
  r.qilv = ((2 * mva * mvb + c1) / (mva * mva + mvb * mvb + c1)) * ((2 * sa * sb + c2) / (sa * sa + sb * sb + c2)) *
           ((sab_v + c2 / 2) / (sa * sb + c2 / 2));
  return r;
}

}  // namespace mf::nodes::eval
