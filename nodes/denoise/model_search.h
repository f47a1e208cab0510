// The optimiser's search on the synthetic model (thesis 3.3.4): a coarse grid over (lambda0, sigma0), then
// Nelder-Mead from its best point, each point scored by the chain's MSE against the pseudo ground truth.
#pragma once
#include <vector>

#include "framework/context.h"
#include "nodes/denoise/diffusion.h"
#include "nodes/denoise/nelder_mead.h"
#include "nodes/denoise/optimise_parameters.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

/// Mean squared difference of two images on one grid (intensity^2), the same for every thread count.
double mse(const Image& a, const Image& b);

/// Search coordinates: x0 = ln(lambda0 / noise_sigma), x1 = sigma0 in mm, inside the box the params'
/// lambda0_per_sigma and sigma0_range_mm give.
class ModelSearch {
 public:
  /// `noisy` and `truth`: the model and its truth on the optimisation region.
  ModelSearch(Image noisy, Image truth, const OptimiseParametersParams& p, const Context& ctx);

  /// The params' diffusion schedule with lambda0 and sigma0_mm at the search point.
  DiffusionSchedule schedule_at(const std::vector<double>& x) const;
  /// The grid_points^2 grid (in parallel), then max_evaluations of Nelder-Mead from its best point, on the
  /// chain with or without the final median; reports progress from progress_from to progress_to.
  NelderMeadResult optimise(bool with_median, double progress_from, double progress_to);

  const Grid& grid() const { return noisy_.grid; }
  /// The bias-corrected, undiffused model's MSE: what any optimum must beat.
  double mse_start() const { return mse_start_; }
  /// Diffusions of the model so far, over every optimise().
  int evaluations() const { return evaluations_; }
  const std::vector<double> lower, upper;

 private:
  double cost(const std::vector<double>& x, bool with_median) const;

  const Image noisy_, truth_;
  const OptimiseParametersParams& p_;
  const Context& ctx_;
  double mse_start_ = 0;
  int evaluations_ = 0;
};

}  // namespace mf::nodes::denoise
