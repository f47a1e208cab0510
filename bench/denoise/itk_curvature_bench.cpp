// ITK reference for the denoising benchmark: CurvatureAnisotropicDiffusionImageFilter + Rician bias
// correction, best of a small grid of (conductance, iterations) against the ground truth (an oracle choice
// that favours ITK). Same cases, noise and metrics as bench_denoise; optional target, needs ITK.
//
//   bench_denoise_itk [--input PATH] [--cases 2d,3d] [--sigmas 5,10,15,20,25] [--csv FILE]
//                     [--conductance 0.5,1,2,3] [--iterations 5,10,20]
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <itkCurvatureAnisotropicDiffusionImageFilter.h>
#include <itkImage.h>
#include <itkImportImageFilter.h>

#include "nodes/denoise/fcm_classify.h"
#include "nodes/denoise/noise_estimate.h"
#include "nodes/denoise/rician.h"
#include "protocol.h"

using namespace mf;

namespace {

template <unsigned D>
Image curvature_ad(const Image& in, double conductance, int iterations) {
  using ItkImage = itk::Image<float, D>;
  auto import = itk::ImportImageFilter<float, D>::New();
  typename ItkImage::SizeType size;
  typename ItkImage::SpacingType spacing;
  for (unsigned a = 0; a < D; ++a) size[a] = static_cast<itk::SizeValueType>(in.grid.dims[a]), spacing[a] = in.grid.spacing[a];
  typename ItkImage::IndexType start;
  start.Fill(0);
  import->SetRegion(typename ItkImage::RegionType(start, size));
  import->SetSpacing(spacing);
  import->SetImportPointer(const_cast<float*>(in.data.data()), in.data.size(), false);
  auto f = itk::CurvatureAnisotropicDiffusionImageFilter<ItkImage, ItkImage>::New();
  f->SetInput(import->GetOutput());
  f->SetConductanceParameter(conductance);
  f->SetNumberOfIterations(iterations);
  f->SetTimeStep(D == 2 ? 0.125 : 0.0625);  // the filter's stability limits at unit spacing
  f->Update();
  Image out(in.grid);
  const float* p = f->GetOutput()->GetBufferPointer();
  std::copy(p, p + out.data.size(), out.data.begin());
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string input = MF_SHARED_DATA "/mr/colin27_t1.nii.gz", csv_path;
  std::vector<std::string> cases{"2d", "3d"};
  std::vector<double> sigmas{5, 10, 15, 20, 25}, conductances{0.5, 1, 2, 3}, iterations{5, 10, 20};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--input") input = v;
    else if (a == "--cases") cases = bench::split(v);
    else if (a == "--sigmas") sigmas = bench::parse_list(v);
    else if (a == "--csv") csv_path = v;
    else if (a == "--conductance") conductances = bench::parse_list(v);
    else if (a == "--iterations") iterations = bench::parse_list(v);
    else throw std::runtime_error("unknown option " + a);
  }
  std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
  if (csv) std::fprintf(csv, "case,sigma,method,mse,mse_masked,ssim,qilv,seconds,note\n");
  const Image truth = bench::load_image(input);
  for (const auto& cs : bench::make_cases(truth, cases))
    for (double sigma : sigmas) {
      const Image noisy = bench::noisy_image(cs.truth, sigma);
      // The same estimated noise level the automatic chain uses, for the bias correction.
      auto np = std::make_shared<Image>(noisy);
      const auto fcm = nodes::denoise::fcm_classify_run({np}, {}, null_context());
      const double s_est =
          *nodes::denoise::noise_estimate_run({np, fcm.labels, nullptr}, {}, null_context()).noise->get("sigma");
      double best = 1e300, best_secs = 0, best_k = 0;
      int best_n = 0;
      bench::Metrics best_m;
      for (double k : conductances)
        for (double n : iterations) {
          const auto t0 = std::chrono::steady_clock::now();
          const Image d = cs.truth.grid.dims[2] == 1 ? curvature_ad<2>(noisy, k, int(n)) : curvature_ad<3>(noisy, k, int(n));
          const Image out = nodes::denoise::bias_correct(d, s_est);
          const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const auto m = bench::measure(out, cs.truth);
          if (m.mse < best) best = m.mse, best_m = m, best_secs = secs, best_k = k, best_n = int(n);
        }
      char note[128];
      std::snprintf(note, sizeof note, "conductance %g, %d iterations (best of %zu), sigma_est %.3f", best_k, best_n,
                    conductances.size() * iterations.size(), s_est);
      std::printf("%s sigma=%-4g itk_curv  mse %8.2f  mse_in %8.2f  ssim %.4f  qilv %.4f  %7.2fs  %s\n", cs.name.c_str(),
                  sigma, best_m.mse, best_m.mse_masked, best_m.ssim, best_m.qilv, best_secs, note);
      std::fflush(stdout);
      if (csv)
        std::fprintf(csv, "%s,%g,itk_curvature,%.4f,%.4f,%.5f,%.5f,%.3f,\"%s\"\n", cs.name.c_str(), sigma, best_m.mse,
                     best_m.mse_masked, best_m.ssim, best_m.qilv, best_secs, note);
    }
  if (csv) std::fclose(csv);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
