// The dense displacement of the current transform at the working resolution of an FFD level, updated by
// composing each elementary FFD instead of re-evaluating the whole chain (issue: "keep a dense field only
// at the working resolution"; the exact chain is sampled where exactness matters).
#pragma once
#include "nodes/types/bspline.h"
#include "nodes/types/image.h"

namespace mf::nodes::registration {

/// u <- the displacement of T o E, where u is T's displacement on its grid and E(x) = x + e(x):
/// u'(x) = e(x) + u(x + e(x)), u trilinear. Where x + e(x) leaves the grid (by at most 0.4 of a control
/// spacing, in the outermost voxels), u is read at the nearest point of the grid. (The level's exact chain,
/// which is its output, was sampled there instead: on a head's border voxels, 12-17% of the composition.)
void compose_elementary(Field& u, const BSplineField& e);

/// The smallest det(I + du/dx) over the grid (field_determinants: central differences), and how many
/// voxels have det <= 0.
struct FieldFolds {
  double min_det = 1;
  std::int64_t folded = 0;
};
FieldFolds field_folds(const Field& u);

}  // namespace mf::nodes::registration
