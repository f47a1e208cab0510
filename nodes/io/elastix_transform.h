// elastix TransformParameters text files (elastix 4.x / 5.x, transformix) read into and written from our
// Transform chain, converting LPS (ITK) to RAS (ours).
//
// What elastix means, checked against elastix 5.0.1's own output (tests/io/elastix_transform_test.cpp):
// - Chain order. A file's InitialTransformParametersFileName names the transform applied *before* it:
//   with HowToCombineTransforms "Compose" elastix's AdvancedCombinationTransform evaluates
//   T(x) = T_current(T_initial(x)) (the "Add" variant, T_initial(x) + T_current(x) - x, is refused). So the
//   deepest file of the chain meets a fixed-space point first and is our elements[0]; the file given is the
//   last element. elastix's usual affine -> B-spline run is therefore [affine, bspline] in our order, the
//   reverse of our own registration's [ffd_k..ffd_1, affine].
// - B-spline grid space. Because of that order, a B-spline's control grid lives in the space *after* the
//   transforms before it (elastix's grid schedule computer places the grid over the fixed image mapped
//   through the initial transform). GridOrigin is the position of control point 0 (GridIndex, normally 0,
//   shifts it); the weights of a cubic BSplineTransform at continuous grid index t use control points
//   floor(t)-1 .. floor(t)+2, as our BSplineField does. TransformParameters hold all x displacements, then
//   all y, then all z (x fastest within each), LPS mm. Direction-like keys (GridDirection, Direction) list
//   each axis's direction in turn. One difference remains: elastix returns zero displacement where the
//   4x4x4 support leaves the grid (continuous index outside [1, size-2) on an axis, i.e. beyond the region
//   it optimised), where our lattice fades smoothly to zero; inside, both are the same function.
// - Dense fields: DeformationFieldTransform with DeformationFieldInterpolationOrder 1 (linear, as our
//   Displacement element); order 0 (nearest neighbour, elastix's default) is refused, we cannot mimic it.
//   Inside the field's grid both agree; within half a voxel outside it ITK extends the border value where
//   ours fades to zero over one voxel, and beyond that both give zero.
// - Relative file names in InitialTransformParametersFileName and DeformationFieldFileName are resolved by
//   elastix from its working directory (it writes "-out" as given). We never consult the working
//   directory: a name is tried relative to the file's folder, then as a bare file name in that folder,
//   which finds elastix's own relative names and chains whose folder was moved.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "framework/context.h"
#include "nodes/types/grid.h"
#include "nodes/types/transform.h"

namespace mf::nodes::io {

/// Longest chain of InitialTransformParametersFileName links read (elastix itself has no limit).
constexpr int kMaxElastixChain = 64;

/// Reads an elastix TransformParameters file and its chain of initial transforms into one Transform
/// (elements[0] = the deepest initial transform). Kinds: AffineTransform, EulerTransform,
/// SimilarityTransform, TranslationTransform, BSplineTransform / RecursiveBSplineTransform (order 3, not
/// cyclic), DeformationFieldTransform (order 1; its .mha/.mhd/.nii field); 2D files (FixedImageDimension
/// 2) become transforms that leave z alone. Every file of the chain is parsed and checked (kind, parameter
/// counts against the grid, dimensions, a loop, the depth) before any element is built. Throws mf::Error
/// naming the file, line and key. `ctx` receives warnings (UseDirectionCosines "false").
std::shared_ptr<Transform> read_elastix_transform(const std::filesystem::path& path, const Context& ctx = null_context());

/// The files write_elastix_transform writes for a chain of `n` elements (n >= 1): `path` holds the last
/// element, elements 0..n-2 go to `<stem>.0.txt`, `<stem>.1.txt`, ... beside it.
std::vector<std::filesystem::path> elastix_chain_paths(const std::filesystem::path& path, std::size_t n);

/// The output grid written when none is given (Size/Spacing/Origin/Direction: transformix's `-def all`,
/// `-jac all` and `-in` work on it): the region of the chain's first deformable element in fixed space.
/// A B-spline gives its lattice's interior (control points 1 .. size-2, what covering_lattice spans: the
/// image it was built for) sampled at a quarter of the control spacing; a dense field gives its grid.
/// Affine elements before it are undone (the region is pulled back through their inverse). nullopt for a
/// purely affine chain.
std::optional<Grid> elastix_reference_grid(const Transform& t);

/// Writes `t` as a chain of TransformParameters files (elastix_chain_paths), each naming the one before
/// it by absolute path in InitialTransformParametersFileName (transformix resolves relative names from
/// its working directory, so only absolute ones work from anywhere). Affine -> AffineTransform (centre 0),
/// B-spline -> BSplineTransform (padded with zero control points so that elastix's valid region covers
/// all of our lattice's support: the same function everywhere), dense field -> DeformationFieldTransform
/// (linear) with its field in `<file stem>.field.mha` beside its text file. `reference` is the output grid
/// written in every file; without it elastix_reference_grid, and for a purely affine chain a single voxel
/// at the origin (then a warning: transformix's -def all would give one voxel). A chain whose elements are
/// all planar (affines that leave z alone, B-splines of one z layer without z displacement) is written as
/// a 2D file, anything else 3D. Every file is written complete beside its final name before any is renamed
/// into place, the given `path` last. An identity is written as one identity AffineTransform.
void write_elastix_transform(const Transform& t, const std::filesystem::path& path, const Grid* reference = nullptr,
                             const Context& ctx = null_context());

}  // namespace mf::nodes::io
