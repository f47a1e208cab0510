// register.elastix: affine and/or B-spline registration by the elastix executable (Debian package `elastix`),
// with the ports of our own chain so that a graph variant compares the two in one line.
#pragma once
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf::nodes::registration {

struct ElastixIn {
  std::shared_ptr<const Image> fixed, moving;
  std::shared_ptr<const Transform> init;  ///< optional: elastix's -t0, applied before what it finds
  std::shared_ptr<const Image> fixed_mask;
};
struct ElastixOut {
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> warped;
  std::shared_ptr<const Scalars> stats;
};
/// Defaults are the benchmark peer's (../shared/bench/regbench/params: AdaptiveStochasticGradientDescent,
/// random-coordinate sampling, smoothing pyramids).
struct ElastixParams {
  std::string stages = "affine+bspline";  ///< affine, bspline, affine+bspline
  std::string metric = "ms";              ///< ms (AdvancedMeanSquares), mi (AdvancedMattesMutualInformation)
  double grid_spacing_vox = 12;           ///< final B-spline control spacing in fixed voxels
  double grid_spacing_mm = 0;             ///< > 0: the final spacing in mm instead
  int resolutions = 4;
  int affine_iterations = 300;            ///< per resolution
  int bspline_iterations = 500;           ///< per resolution
  int samples = 4096;                     ///< NumberOfSpatialSamples per iteration
  int histogram_bins = 32;                ///< mi only
  int seed = 121212;                      ///< elastix's RandomSeed
  int threads = 0;                        ///< 0 = the run's thread budget
};

/// The elastix parameter file of one stage ("affine" or "bspline"); `first` says whether it is the first
/// stage (which initialises by centres of gravity).
std::string elastix_parameter_text(const std::string& stage, bool first, const ElastixParams& p);

ElastixOut elastix_run(const ElastixIn& in, const ElastixParams& p, const Context& ctx);
NodeType elastix_node();

}  // namespace mf::nodes::registration
