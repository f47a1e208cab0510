#include "nodes/eval/image_similarity.h"

#include "nodes/eval/similarity.h"

namespace mf::nodes::eval {

ImageSimilarityOut image_similarity_run(const ImageSimilarityIn& in, const ImageSimilarityParams& p, const Context&) {
  const Image& ref = *in.reference;
  if (in.mask) require_same_grid(in.mask->grid, ref.grid, "input 'mask'", "input 'reference'");
  std::vector<std::uint8_t> mask(ref.data.size());
  for (std::size_t v = 0; v < mask.size(); ++v)
    mask[v] = in.mask ? in.mask->data[v] > 0.5f : ref.data[v] > p.mask_threshold;
  const Similarity all = image_similarity(*in.image, ref, nullptr, p.peak, p.window_sigma_vox);
  const Similarity in_mask = image_similarity(*in.image, ref, &mask, p.peak, p.window_sigma_vox);
  auto out = std::make_shared<Scalars>();
  out->set("mse", all.mse, "intensity^2")
      .set("psnr", all.psnr, "dB")
      .set("ssim", all.ssim)
      .set("qilv", all.qilv)
      .set("mse_masked", in_mask.mse, "intensity^2")
      .set("psnr_masked", in_mask.psnr, "dB")
      .set("ssim_masked", in_mask.ssim)
      .set("qilv_masked", in_mask.qilv)
      .set("masked_voxels", static_cast<double>(in_mask.voxels));
  return {out};
}

NodeType image_similarity_node() {
  return NodeSpec<ImageSimilarityIn, ImageSimilarityOut, ImageSimilarityParams>("eval.image_similarity", 1)
      .doc("Full-reference quality of `image` against `reference`: MSE, PSNR (10 log10(peak^2 / MSE), capped at "
           "999 dB for identical images), SSIM (Wang et al. 2004) and QILV (Aja-Fernandez et al. 2006, more "
           "sensitive to edge blur than to noise), over the whole image and over a mask (the mask input, or "
           "reference > mask_threshold: the thesis left the background out for the unbiased filters).")
      .input("image", &ImageSimilarityIn::image, "image to judge, e.g. a denoised image")
      .input("reference", &ImageSimilarityIn::reference, "ground truth on the same grid")
      .optional_input("mask", &ImageSimilarityIn::mask, "region for the *_masked metrics (> 0.5)")
      .output("metrics", &ImageSimilarityOut::metrics,
              "mse, psnr, ssim, qilv and their *_masked versions, masked_voxels")
      .param("peak", &ImageSimilarityParams::peak, "intensity", in_range(1e-9, 1e12), "dynamic range L (255 for 8 bits)")
      .param("mask_threshold", &ImageSimilarityParams::mask_threshold, "intensity", any_value(),
             "reference intensity above which a voxel is in the default mask")
      .param("window_sigma_vox", &ImageSimilarityParams::window_sigma_vox, "vox", in_range(0.1, 20.0),
             "sd of the SSIM/QILV Gaussian window")
      .run(&image_similarity_run);
}

}  // namespace mf::nodes::eval
