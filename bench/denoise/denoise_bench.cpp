// Denoising benchmark (issue 4, thesis chapter 3 protocol): colin27 + Rician noise sigma = 5..25, mid-axial
// slice and volume; every denoiser's MSE, SSIM, QILV and run time, with the oracle AD as a reference.
//
//   bench_denoise [--input PATH] [--cases 2d,3d] [--sigmas 5,10,15,20,25] [--methods all|a,b,..]
//                 [--csv FILE] [--oracle-subvolume 0] [--region subvolume|axial_slice|all]
//                 [--subvolume 48] [--grid 5] [--thesis-objective] [--refine 12] [--refine-subvolume 96]
//                 [--small-nlm-3d] [--scheme aos|explicit] [--m 1] [--dt 0] [--alpha 10] [--beta 0]   (the diffusion
//                 schedule of aadm and oracle; node defaults unless given)
// The defaults of the automatic chain (aadm) are those of graphs/mr_denoise.yaml; --thesis-objective scores
// the optimiser on AD + bias correction only (thesis eq. 3.17) instead of the whole chain with its median,
// --region axial_slice optimises on the middle axial slice as the thesis did.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/denoise/anisotropic_diffusion.h"
#include "nodes/denoise/bias_correct.h"
#include "nodes/denoise/fcm_classify.h"
#include "nodes/denoise/gaussian.h"
#include "nodes/denoise/lmmse.h"
#include "nodes/denoise/nlm.h"
#include "nodes/denoise/noise_estimate.h"
#include "nodes/denoise/optimise_parameters.h"
#include "nodes/denoise/perona_malik.h"
#include "nodes/denoise/synthetic_model.h"
#include "nodes/filter/median.h"
#include "protocol.h"

using namespace mf;
using namespace mf::nodes;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Options {
  std::string input = MF_SHARED_DATA "/mr/colin27_t1.nii.gz";
  std::vector<std::string> cases{"2d", "3d"};
  std::vector<double> sigmas{5, 10, 15, 20, 25};
  std::vector<std::string> methods{"noisy", "aadm", "oracle", "gaussian", "adpm", "adbl", "lmmse", "nlm", "unlm"};
  std::string csv;
  int oracle_subvolume = 0;  // 3D oracle on a centred cube of this edge; 0 = the whole volume (~1 min a sigma)
  // The automatic chain's settings, as in graphs/mr_denoise.yaml.
  std::string region = "subvolume";
  bool median_in_objective = true;
  int subvolume = 48;
  int grid = 5;
  int refine = denoise::OptimiseParametersParams{}.refine_evaluations;  // --refine 0: the model's optimum
  int refine_subvolume = denoise::OptimiseParametersParams{}.refine_subvolume_vox;
  // The diffusion schedule of aadm and oracle (node defaults unless given): --scheme, --m, and in mm^2 --dt,
  // --alpha, --beta (the params dt_mm2, alpha_mm2, beta_mm2).
  denoise::AnisotropicDiffusionParams ad;
  bool small_nlm_3d = false;  // --small-nlm-3d: 7^3 search / 3^3 patch in 3D instead of the 11^3 / 5^3
};

// The optimiser diffuses with the same schedule as the AD node (its params derive from the schedule).
void copy_schedule(const Options& o, denoise::OptimiseParametersParams& op) {
  static_cast<denoise::DiffusionSchedule&>(op) = o.ad;
}

// AD -> bias correction -> median if sigma > 5: the post-optimisation half of the chain (thesis 3.3.5).
Image diffuse_and_finish(const Options& o, const Image& noisy, double lambda0, double sigma0, double sigma,
                         bool median = true) {
  denoise::AnisotropicDiffusionParams ad = o.ad;
  ad.lambda0 = lambda0;
  ad.sigma0_mm = sigma0;
  auto img = std::make_shared<Image>(noisy);
  auto d = denoise::anisotropic_diffusion_run({img}, ad, null_context()).denoised;
  denoise::BiasCorrectParams bc;
  bc.noise_sigma = sigma;
  auto c = denoise::bias_correct_run({d}, bc, null_context()).corrected;
  if (!median) return *c;
  filter::MedianParams mp;
  mp.threshold = 5;
  mp.noise_sigma = sigma;
  return *filter::median_run({c}, mp, null_context()).filtered;
}

struct Chain {
  Image out;
  double sigma = 0, lambda0 = 0, sigma0 = 0;
  bool median = true;  // the optimiser's SURE decision
  std::string stages;
};

// The automatic chain of graphs/mr_denoise.yaml, node by node.
Chain aadm(const Image& noisy_in, const Options& o) {
  Chain c;
  char buf[320];
  auto noisy = std::make_shared<Image>(noisy_in);
  auto t = std::chrono::steady_clock::now();
  denoise::FcmClassifyParams fp;  // classes: 5 spread over the intensity range, nu 0.7
  const auto fcm = denoise::fcm_classify_run({noisy}, fp, null_context());
  const double t_fcm = seconds_since(t);
  t = std::chrono::steady_clock::now();
  c.sigma = *denoise::noise_estimate_run({noisy, fcm.labels, nullptr}, {}, null_context()).noise->get("sigma");
  denoise::SyntheticModelParams sp;
  sp.sigma = c.sigma;
  const auto model = denoise::synthetic_model_run({fcm.pseudo_truth}, sp, null_context()).noisy;
  const double t_model = seconds_since(t);
  t = std::chrono::steady_clock::now();
  denoise::OptimiseParametersParams op;
  op.noise_sigma = c.sigma;
  op.region = o.region;
  op.subvolume_vox = o.subvolume;
  op.grid_points = o.grid;
  op.median_threshold = o.median_in_objective ? 5 : 0;
  op.refine_evaluations = o.refine;
  op.refine_subvolume_vox = o.refine_subvolume;
  copy_schedule(o, op);
  const auto params = denoise::optimise_parameters_run({model, fcm.pseudo_truth, noisy}, op, null_context()).params;
  const double t_opt = seconds_since(t);
  c.lambda0 = *params->get("lambda0");
  c.sigma0 = *params->get("sigma0");
  t = std::chrono::steady_clock::now();
  c.median = *params->get("median") > 0.5;
  c.out = diffuse_and_finish(o, noisy_in, c.lambda0, c.sigma0, c.sigma, c.median);
  const double t_ad = seconds_since(t);
  std::snprintf(buf, sizeof buf,
                "fcm %.2fs (%d it), noise+model %.2fs, optimise %.2fs (%d evals, model mse %.2f from %.2f), "
                "SURE %.2f from %.2f (coverage %.3f), AD+bias+median %.2fs",
                t_fcm, int(*fcm.centres->get("iterations")), t_model, t_opt, int(*params->get("evaluations")),
                *params->get("mse"), *params->get("mse_start"), params->get("sure_refined").value_or(0),
                params->get("sure_start").value_or(0), params->get("sure_coverage").value_or(0), t_ad);
  c.stages = buf;
  return c;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--input") o.input = next();
    else if (a == "--cases") o.cases = bench::split(next());
    else if (a == "--sigmas") o.sigmas = bench::parse_list(next());
    else if (a == "--methods") {
      const std::string m = next();
      if (m != "all") o.methods = bench::split(m);
    } else if (a == "--csv") o.csv = next();
    else if (a == "--oracle-subvolume") o.oracle_subvolume = std::stoi(next());
    else if (a == "--region") o.region = next();
    else if (a == "--thesis-objective") o.median_in_objective = false;
    else if (a == "--grid") o.grid = std::stoi(next());
    else if (a == "--subvolume") o.subvolume = std::stoi(next());
    else if (a == "--refine") o.refine = std::stoi(next());
    else if (a == "--refine-subvolume") o.refine_subvolume = std::stoi(next());
    else if (a == "--small-nlm-3d") o.small_nlm_3d = true;
    else if (a == "--scheme") o.ad.scheme = next();
    else if (a == "--m") o.ad.m = std::stoi(next());
    else if (a == "--dt") o.ad.dt_mm2 = std::stod(next());
    else if (a == "--alpha") o.ad.alpha_mm2 = std::stod(next());
    else if (a == "--beta") o.ad.beta_mm2 = std::stod(next());
    else throw std::runtime_error("unknown option " + a);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
  if (csv) std::fprintf(csv, "case,sigma,method,mse,mse_masked,ssim,qilv,seconds,note\n");
  const Image truth = bench::load_image(o.input);
  std::printf("input %s: %s\n", o.input.c_str(), truth.summary().c_str());
  for (const auto& cs : bench::make_cases(truth, o.cases)) {
    for (double sigma : o.sigmas) {
      const Image noisy = bench::noisy_image(cs.truth, sigma);
      auto noisy_ptr = std::make_shared<Image>(noisy);
      double sigma_est = 0, aadm_lambda0 = 0, aadm_sigma0 = 0;
      auto report = [&](const std::string& method, const Image& out, double secs, const std::string& note) {
        const auto m = bench::measure(out, cs.truth);
        std::printf("%s sigma=%-4g %-9s mse %8.2f  mse_in %8.2f  ssim %.4f  qilv %.4f  %7.2fs  %s\n", cs.name.c_str(),
                    sigma, method.c_str(), m.mse, m.mse_masked, m.ssim, m.qilv, secs, note.c_str());
        std::fflush(stdout);
        if (csv) {
          std::fprintf(csv, "%s,%g,%s,%.4f,%.4f,%.5f,%.5f,%.3f,\"%s\"\n", cs.name.c_str(), sigma, method.c_str(), m.mse,
                       m.mse_masked, m.ssim, m.qilv, secs, note.c_str());
          std::fflush(csv);
        }
      };
      std::map<std::string, std::function<void()>> run;
      run["noisy"] = [&] { report("noisy", noisy, 0, ""); };
      run["truth_median"] = [&] {  // what the final median alone costs: the 3^d median of the noise-free image
        report("truth_median", filter::median3(cs.truth), 0, "3^d median of the ground truth, no noise");
      };
      run["aadm"] = [&] {
        const auto t = std::chrono::steady_clock::now();
        const Chain c = aadm(noisy, o);
        sigma_est = c.sigma;
        aadm_lambda0 = c.lambda0;
        aadm_sigma0 = c.sigma0;
        char note[400];
        std::snprintf(note, sizeof note, "sigma_est %.3f lambda0 %.3f sigma0 %.3f median %s; %s", c.sigma, c.lambda0,
                      c.sigma0, c.median ? "on" : "off",
                      c.stages.c_str());
        report("aadm", c.out, seconds_since(t), note);
      };
      run["aadm_nomedian"] = [&] {  // the same parameters as aadm, without the final median
        if (!(aadm_lambda0 > 0)) throw std::runtime_error("aadm_nomedian needs aadm before it in --methods");
        const auto t = std::chrono::steady_clock::now();
        const Image out = diffuse_and_finish(o, noisy, aadm_lambda0, aadm_sigma0, sigma_est, false);
        report("aadm_nomedian", out, seconds_since(t), "AD + bias correction only");
      };
      run["oracle"] = [&] {
        // (lambda0, sigma0) optimised against the truth, for the chain with the median (when sigma > 5) and
        // without it; the better of the two, as the automatic chain also chooses.
        const auto t = std::chrono::steady_clock::now();
        denoise::OptimiseParametersParams op;
        op.noise_sigma = sigma_est > 0 ? sigma_est : sigma;
        op.region = cs.name == "3d" && o.oracle_subvolume > 0 ? "subvolume" : "all";
        op.subvolume_vox = o.oracle_subvolume;
        copy_schedule(o, op);
        const auto truth = std::make_shared<Image>(cs.truth);
        // score_median: the optimiser scores the median too; apply_median: the chain ends with it (sigma > 5).
        auto optimised = [&](bool score_median, bool apply_median) {
          op.median_threshold = score_median ? 5 : 0;
          const auto p = denoise::optimise_parameters_run({noisy_ptr, truth, nullptr}, op, null_context()).params;
          return std::make_pair(diffuse_and_finish(o, noisy, *p->get("lambda0"), *p->get("sigma0"), op.noise_sigma,
                                                   apply_median),
                                p);
        };
        auto best = optimised(o.median_in_objective, true);
        bool median = op.noise_sigma > 5;
        if (median) {
          auto plain = optimised(false, false);
          if (bench::measure(plain.first, cs.truth).mse < bench::measure(best.first, cs.truth).mse)
            best = std::move(plain), median = false;
        }
        char note[200];
        std::snprintf(note, sizeof note, "lambda0 %.3f sigma0 %.3f, median %s (optimised on %s)",
                      *best.second->get("lambda0"), *best.second->get("sigma0"), median ? "on" : "off",
                      op.region == "all" ? "the whole image" : "a centred sub-volume");
        report("oracle", best.first, seconds_since(t), note);
      };
      auto simple = [&](const std::string& name, const std::function<std::shared_ptr<const Image>()>& f,
                        const std::string& note) {
        run[name] = [&, name, f, note] {
          const auto t = std::chrono::steady_clock::now();
          const auto out = f();
          report(name, *out, seconds_since(t), note);
        };
      };
      auto est = [&] { return sigma_est > 0 ? sigma_est : sigma; };
      simple("gaussian", [&] { return denoise::gaussian_run({noisy_ptr}, {}, null_context()).denoised; }, "sigma 1 mm");
      simple("adpm", [&] { return denoise::perona_malik_run({noisy_ptr}, {}, null_context()).denoised; }, "90% gradient");
      simple("adbl", [&] {
        denoise::PeronaMalikParams p;
        p.rule = "adbl";
        p.noise_sigma = est();
        return denoise::perona_malik_run({noisy_ptr}, p, null_context()).denoised;
      }, "lambda 2 sigma_est");
      simple("lmmse", [&] { return denoise::lmmse_run({noisy_ptr}, {}, null_context()).denoised; }, "5^d, own sigma");
      auto nlm = [&](bool unbiased) {
        denoise::NlmParams p;
        p.unbiased = unbiased;
        p.noise_sigma = est();
        if (cs.name == "3d" && o.small_nlm_3d) p.search_radius_vox = 3, p.patch_radius_vox = 1;
        return denoise::nlm_run({noisy_ptr}, p, null_context()).denoised;
      };
      const std::string nlm_note = cs.name != "3d"    ? "h 1.2 sigma_est, search 11^2, patch 5^2"
                                   : o.small_nlm_3d ? "h 1.2 sigma_est, search 7^3, patch 3^3"
                                                    : "h 1.2 sigma_est, search 11^3, patch 5^3";
      simple("nlm", [&] { return nlm(false); }, nlm_note);
      simple("unlm", [&] { return nlm(true); }, nlm_note);
      for (const auto& m : o.methods) {
        auto it = run.find(m);
        if (it == run.end()) throw std::runtime_error("unknown method " + m);
        it->second();
      }
    }
  }
  if (csv) std::fclose(csv);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
