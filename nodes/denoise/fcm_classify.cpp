#include "nodes/denoise/fcm_classify.h"

#include <string>

#include "nodes/denoise/fcm.h"

namespace mf::nodes::denoise {

FcmClassifyOut fcm_classify_run(const FcmClassifyIn& in, const FcmClassifyParams& p, const Context& ctx) {
  const Image& img = *in.image;
  const std::vector<double> init = p.prototypes.empty() ? spread_prototypes(img, p.classes) : p.prototypes;
  FcmSettings s;
  s.nu = p.nu;
  s.max_iterations = p.max_iterations;
  s.tolerance = p.tolerance;
  FcmResult r = fcm_s(img, init, s, ctx);
  if (!r.converged)
    ctx.log("fcm_s did not converge in " + std::to_string(r.iterations) + " iterations; the classes are usable, "
            "raise max_iterations for a tighter fit");
  auto truth = std::make_shared<Image>(img.grid);
  for (std::size_t k = 0; k < truth->data.size(); ++k)
    truth->data[k] = static_cast<float>(r.centres[static_cast<std::size_t>(r.labels.data[k])]);
  auto centres = std::make_shared<Scalars>();
  centres->set("classes", static_cast<double>(r.centres.size()));
  for (std::size_t i = 0; i < r.centres.size(); ++i) centres->set("centre_" + std::to_string(i), r.centres[i], "intensity");
  centres->set("iterations", r.iterations).set("converged", r.converged ? 1.0 : 0.0);
  return {std::make_shared<Image>(std::move(r.labels)), truth, centres};
}

NodeType fcm_classify_node() {
  return NodeSpec<FcmClassifyIn, FcmClassifyOut, FcmClassifyParams>("denoise.fcm_classify", 1)
      .doc("Spatially regularised fuzzy C-means (FCM_S, Ahmed et al. 2002; thesis eq. 3.10), fuzziness 2, over the "
           "8 (2D) or 26 (3D) neighbours. Gives the rough contrast model the AD parameters are tuned on: labels "
           "(0 = darkest class, the background), class centres, and the piecewise-constant pseudo ground truth "
           "(each voxel = its class centre). Start from explicit prototypes or from `classes` centres spread "
           "between the 0.5 and 99.5 percentiles (the default, independent of the intensity scale).")
      .input("image", &FcmClassifyIn::image, "noisy magnitude image, 2D or 3D")
      .output("labels", &FcmClassifyOut::labels, "class index per voxel, 0 = darkest")
      .output("pseudo_truth", &FcmClassifyOut::pseudo_truth, "each voxel replaced by its class centre")
      .output("centres", &FcmClassifyOut::centres, "classes, centre_0.. (ascending), iterations, converged")
      .param("classes", &FcmClassifyParams::classes, "", in_range(2, 32), "class count when prototypes is empty")
      .param("prototypes", &FcmClassifyParams::prototypes, "intensity", any_value(),
             "initial class centres (the thesis used [0, 25, 50, 100, 150] on 8-bit images); overrides classes")
      .param("nu", &FcmClassifyParams::nu, "", in_range(0.0, 10.0), "neighbourhood factor: 0.7, or 0.85 when very noisy")
      .param("max_iterations", &FcmClassifyParams::max_iterations, "", in_range(1, 10000), "iteration cap")
      .param("tolerance", &FcmClassifyParams::tolerance, "", in_range(0.0, 1.0),
             "stop when no centre moves more than this fraction of the intensity range")
      .check([](const FcmClassifyParams& p) -> std::pair<std::string, std::string> {
        if (p.prototypes.size() == 1) return {"prototypes has one value", "give at least two prototypes, or none to use classes"};
        return {};
      })
      .run(&fcm_classify_run);
}

}  // namespace mf::nodes::denoise
