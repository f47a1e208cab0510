// denoise.optimise_parameters: (lambda0, sigma0) minimising the MSE of the bias-corrected diffusion of the
// synthetic model against its pseudo ground truth (thesis 3.3.4): a coarse grid, then Nelder-Mead; given
// the real image, SURE on it decides the final median and, at low noise, refines the pair.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "nodes/denoise/diffusion.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"

namespace mf::nodes::denoise {

struct OptimiseParametersIn {
  std::shared_ptr<const Image> noisy, truth;
  std::shared_ptr<const Image> image;  ///< optional: the real noisy image, to decide the median on (SURE)
};
struct OptimiseParametersOut { std::shared_ptr<const Scalars> params; };
/// The schedule it diffuses with is its base, declared by the same schedule_params as the diffusion node's,
/// so the two cannot drift apart; lambda0 and sigma0_mm are what it searches, not params.
struct OptimiseParametersParams : DiffusionSchedule {
  // Declared, so that `{}` value-initialises rather than aggregate-initialises the base, which GCC 12
  // falsely warns leaves the base's strings uninitialised (-Wmaybe-uninitialized).
  OptimiseParametersParams() = default;
  double noise_sigma = 0.0;                       ///< Rician sd, for bias correction and the lambda range
  std::vector<double> lambda0_per_sigma{0.03, 3.0};  ///< search range of lambda0 / noise_sigma (per mm)
  std::vector<double> sigma0_range_mm{0.0, 4.0};
  int grid_points = 6;                            ///< per axis (lambda log-spaced, sigma linear)
  int max_evaluations = 40;                       ///< Nelder-Mead budget after the grid
  std::string region = "axial_slice";             ///< all | axial_slice | subvolume
  int slice_index = -1;                           ///< axial (z) slice; -1 = the middle one
  int subvolume_vox = 64;                         ///< edge of the centred cube for region = subvolume
  /// Score the chain's final output: the 3^d median follows the bias correction when noise_sigma >
  /// median_threshold (as filter.median does in the graph); <= 0 never (the thesis's objective, eq. 3.17).
  double median_threshold = 0.0;
  /// With the real image: Nelder-Mead on the chain's SURE over a centred cube of the image, from the
  /// model's optimum, for this many evaluations (two diffusions each); 0 = keep the model's optimum (thesis).
  int refine_evaluations = 12;
  int refine_subvolume_vox = 96;  ///< edge of that cube (a 2D image is used whole)
};

OptimiseParametersOut optimise_parameters_run(const OptimiseParametersIn& in, const OptimiseParametersParams& p,
                                              const Context& ctx);
NodeType optimise_parameters_node();

/// The region of `img` the optimiser works on (a copy; the whole image for region = all or a 2D image).
Image optimisation_region(const Image& img, const std::string& region, int slice_index, int subvolume_vox);

}  // namespace mf::nodes::denoise
