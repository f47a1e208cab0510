#include "nodes/denoise/nlm.h"

#include <algorithm>
#include <cmath>

#include "nodes/denoise/fast_math.h"
#include "nodes/image/local_stats.h"

namespace mf::nodes::denoise {

using image::Dims;
using image::box_count;
using image::box_sum;

namespace {

// Output slabs along the last axis with more than one voxel; each slab is filtered on its own (with a
// patch-radius halo), so chunks are independent and the result does not depend on the thread count.
struct Slab {
  std::int64_t y0, y1, z0, z1;  // local block rows [y0, y1) x [z0, z1), halo included
  std::int64_t oy0, oy1, oz0, oz1;  // output part
};

}  // namespace

NlmOut nlm_run(const NlmIn& in, const NlmParams& p, const Context& ctx) {
  if (!(p.noise_sigma > 0))
    throw Error("non-local means needs the noise level but noise_sigma is 0",
                "bind it to the noise estimate, e.g. noise_sigma: {from: sigma.noise, key: sigma}");
  const Image& img = *in.image;
  const Dims d = img.grid.dims;
  const float inv_h2 = static_cast<float>(1.0 / ((p.h_per_sigma * p.noise_sigma) * (p.h_per_sigma * p.noise_sigma)));
  const std::vector<float>& u = img.data;
  std::vector<float> val = u;
  if (p.unbiased)
    for (float& v : val) v = v * v;
  int sr[3], pr[3];
  for (int a = 0; a < 3; ++a) {
    sr[a] = d[a] > 1 ? p.search_radius_vox : 0;
    pr[a] = d[a] > 1 ? p.patch_radius_vox : 0;
  }
  const int axis = d[2] > 1 ? 2 : 1;
  const std::int64_t thickness = axis == 2 ? 4 : 8;
  const std::int64_t slabs = (d[axis] + thickness - 1) / thickness;
  auto out = std::make_shared<Image>(img.grid);
  const float exp_floor = opaque(kExpFloor);

  parallel_for(0, slabs, 1, [&](std::int64_t s0, std::int64_t s1) {
    for (std::int64_t s = s0; s < s1; ++s) {
      ctx.check_cancelled();
      Slab b{0, d[1], 0, d[2], 0, d[1], 0, d[2]};
      const std::int64_t a0 = s * thickness, a1 = std::min(d[axis], a0 + thickness);
      const std::int64_t h0 = std::max<std::int64_t>(0, a0 - pr[axis]), h1 = std::min(d[axis], a1 + pr[axis]);
      if (axis == 2) b.z0 = h0, b.z1 = h1, b.oz0 = a0, b.oz1 = a1;
      else b.y0 = h0, b.y1 = h1, b.oy0 = a0, b.oy1 = a1;
      const Dims ld{d[0], b.y1 - b.y0, b.z1 - b.z0};
      const std::int64_t ln = ld[0] * ld[1] * ld[2];
      std::vector<float> diff(static_cast<std::size_t>(ln)), wsum(ln, 0.0f), vsum(ln, 0.0f), wmax(ln, 0.0f);
      const std::vector<float> count = box_count(ld, p.patch_radius_vox);
      for (int oz = -sr[2]; oz <= sr[2]; ++oz)
        for (int oy = -sr[1]; oy <= sr[1]; ++oy)
          for (int ox = -sr[0]; ox <= sr[0]; ++ox) {
            if (ox == 0 && oy == 0 && oz == 0) continue;
            // Squared differences to the shifted image (shift clamped at the border) on the block.
            for (std::int64_t k = b.z0; k < b.z1; ++k)
              for (std::int64_t j = b.y0; j < b.y1; ++j) {
                const std::int64_t jj = std::clamp<std::int64_t>(j + oy, 0, d[1] - 1);
                const std::int64_t kk = std::clamp<std::int64_t>(k + oz, 0, d[2] - 1);
                const float* a = u.data() + img.grid.index(0, j, k);
                const float* c = u.data() + img.grid.index(0, jj, kk);
                float* o = diff.data() + ld[0] * ((j - b.y0) + ld[1] * (k - b.z0));
                for (std::int64_t i = 0; i < d[0]; ++i) {
                  const float t = a[i] - c[std::clamp<std::int64_t>(i + ox, 0, d[0] - 1)];
                  o[i] = t * t;
                }
              }
            const std::vector<float> patch = box_sum(diff, ld, p.patch_radius_vox);
            for (std::int64_t k = b.oz0; k < b.oz1; ++k) {
              if (k + oz < 0 || k + oz >= d[2]) continue;
              for (std::int64_t j = b.oy0; j < b.oy1; ++j) {
                if (j + oy < 0 || j + oy >= d[1]) continue;
                const std::int64_t l = ld[0] * ((j - b.y0) + ld[1] * (k - b.z0));
                const float* vs = val.data() + img.grid.index(0, j + oy, k + oz);
                const std::int64_t i0 = std::max<std::int64_t>(0, -ox), i1 = std::min<std::int64_t>(d[0], d[0] - ox);
                for (std::int64_t i = i0; i < i1; ++i) {
                  const float w = exp_neg(-patch[l + i] / count[l + i] * inv_h2, exp_floor);
                  wsum[l + i] += w;
                  vsum[l + i] += w * vs[i + ox];
                  wmax[l + i] = std::max(wmax[l + i], w);
                }
              }
            }
          }
      // The centre voxel weighs as much as its most similar neighbour (Buades et al. 2005; Manjon et al. 2008).
      const float two_s2 = static_cast<float>(2 * p.noise_sigma * p.noise_sigma);
      for (std::int64_t k = b.oz0; k < b.oz1; ++k)
        for (std::int64_t j = b.oy0; j < b.oy1; ++j) {
          const std::int64_t l = ld[0] * ((j - b.y0) + ld[1] * (k - b.z0)), g = img.grid.index(0, j, k);
          for (std::int64_t i = 0; i < d[0]; ++i) {
            const float wt = wsum[l + i] + wmax[l + i];
            float e = wt > 0 ? (vsum[l + i] + wmax[l + i] * val[g + i]) / wt : val[g + i];
            if (p.unbiased) e = std::sqrt(std::max(e - two_s2, 0.0f));
            out->data[g + i] = e;
          }
        }
    }
  });
  return {out};
}

NodeType nlm_node() {
  return NodeSpec<NlmIn, NlmOut, NlmParams>("denoise.nlm", 1)
      .doc("Non-local means (Buades et al. 2005): each voxel becomes the weighted mean of its (2s+1)^d search "
           "window, weights exp(-d^2 / h^2) with d^2 the mean squared difference of (2p+1)^d patches, h = "
           "h_per_sigma * noise_sigma, the centre weighted as its most similar neighbour. unbiased = true is "
           "UNLM (Manjon et al. 2008): the weighted mean of M^2, then sqrt(max(. - 2 sigma^2, 0)). Defaults are "
           "the thesis's UNLM settings (11^d search, 5^d patch, h = 1.2 sigma).")
      .input("image", &NlmIn::image, "noisy magnitude image")
      .output("denoised", &NlmOut::denoised, "filtered image")
      .param("unbiased", &NlmParams::unbiased, "", any_value(), "UNLM Rician bias removal")
      .param("noise_sigma", &NlmParams::noise_sigma, "intensity", at_least(0.0), "noise sd (required)")
      .param("h_per_sigma", &NlmParams::h_per_sigma, "", in_range(0.01, 100.0), "filtering strength h / sigma")
      .param("search_radius_vox", &NlmParams::search_radius_vox, "vox", in_range(1, 20), "search window radius")
      .param("patch_radius_vox", &NlmParams::patch_radius_vox, "vox", in_range(0, 10), "patch radius")
      .run(&nlm_run);
}

}  // namespace mf::nodes::denoise
