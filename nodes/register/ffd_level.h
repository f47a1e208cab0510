// register.ffd_level: one B-spline control-grid level of the discrete registration (thesis section 4.3):
// each cycle labels every control point with one of 6n+1 axis displacements by an MRF, and the labelling
// becomes an elementary FFD composed onto the incoming transform.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "framework/node_spec.h"
#include "nodes/types/image.h"
#include "nodes/types/scalars.h"
#include "nodes/types/transform.h"

namespace mf::nodes::registration {

struct FfdLevelIn {
  std::shared_ptr<const Image> fixed, moving;
  std::shared_ptr<const Transform> init;
  std::shared_ptr<const Image> fixed_mask;
};
struct FfdLevelOut {
  std::shared_ptr<const Transform> transform;
  std::shared_ptr<const Image> warped;
  std::shared_ptr<const Scalars> stats;
};
struct FfdLevelParams {
  double spacing_mm = 20.0;
  int labels = 5;                   ///< n: steps per axis direction, 6n+1 labels
  int cycles = 5;
  double label_factor = 0.67;       ///< label range multiplier per cycle
  double max_displacement = 0.4;    ///< first cycle's range as a fraction of the spacing (< 0.4032: injective)
  double lambda = 1.0;              ///< smoothness weight: lambda * |u_p - u_q|^2 / spacing^2 per edge
  std::string metric = "sad";
  std::string solver = "trws";
  double support = 0.5;             ///< data window half-width, in control spacings
  double working_spacing_mm = 0.0;  ///< voxel size of the data cost, at least the fixed image's;
                                    ///< 0 = spacing / 5 (spacing / 10 for nmi)
  double smoothing_mm = 0.0;        ///< scale the images are anti-aliased to (0: the working spacing)
  int solver_iterations = 3;        ///< TRW-S at most (realreg case A: 3, 5, 10 and 30 give the same head overlap)
  int refine_iterations = 0;        ///< after the cycles, L-BFGS-B iterations of one continuous elementary FFD (0: none)
  std::int64_t refine_samples = 50000;  ///< random working-grid points of its data term
};

FfdLevelOut ffd_level_run(const FfdLevelIn& in, const FfdLevelParams& p, const Context& ctx);
NodeType ffd_level_node();

}  // namespace mf::nodes::registration
