morphflow: 1
doc: >
  Mono-modal registration of a patient image (moving) to the atlas image (fixed), thesis section 4.3 with
  the face-case settings of chapter 6 (SAD, 25 mm initial control spacing, 3 levels of 5 cycles): the
  moving image's intensities are matched to the fixed image's first (two MR scanners), then an affine on a
  3-level pyramid, then a coarse B-spline level at 50 mm (ffd0) and the thesis's three (ffd1-ffd3), whose
  spacing halves. lambda is 10, not the thesis's 200: our pairwise term is lambda |u_p - u_q|^2 /
  spacing^2 against the window's mean absolute difference, and 200 over-smooths (realreg case A, seg3d_t1
  -> colin27 at 0.8 mm: head Dice 0.987 / ASSD 0.90 mm at 200, 0.993 / 0.55 mm at 20; the regbench
  phantom: 1.35 / 0.92 voxel mean error). --set ffdN.lambda=200 for the thesis's. The total transform maps
  atlas points to patient points; `field` is its displacement on the atlas grid (transformix convention).
inputs:
  fixed:  {type: image, doc: "atlas image (the transform's domain)", default: ../../shared/data/mr/colin27_t1.nii.gz}
  moving: {type: image, doc: "patient image", default: ../../shared/data/mr/seg3d_t1.nii.gz}
  fixed_mask: {type: image, optional: true, doc: "where the metric counts on the atlas (above 0.5), e.g. the head; default: everywhere"}
nodes:
  match:  {type: image.match_intensity, in: {moving: moving, fixed: fixed}}
  affine: {type: register.affine, in: {fixed: fixed, moving: match.matched, fixed_mask: fixed_mask}, params: {transform: affine, metric: sad}}
  # The two coarser levels end with a continuous refinement of their energy (L-BFGS-B iterations on one
  # more elementary FFD, docs/registration.md): the labellings' axis moves leave it short of its minimum.
  # ffd1 and ffd2 compute their data cost on grids finer than the scale they smooth the images to
  # (smoothing_mm): on a grid as coarse as the smoothing, trilinear interpolation of the working images blurs
  # them by as much again, most at half-voxel shifts, so the cost pulls the field towards whole working
  # voxels (started from the true field, ffd1 moved 0.82 voxel away from it; 0.42 on a grid twice as fine).
  # Every level's window reaches one spacing (support 1), so a point on an edge sees the texture beside it.
  # regbench seeds 1, 2 at 128^3 and 256x256x160, mean error: 0.732 / 0.634 / 0.841 / 0.997 voxel (lambda
  # 20, refinement 20 iterations at ffd1 and ffd2, support 0.5, grids at spacing / 5) -> 0.540 / 0.455 /
  # 0.636 / 0.803, for about 0.6 s at 256x256x160; realreg case A head Dice / ASSD 0.99303 / 0.540 ->
  # 0.99311 / 0.545 mm (bench/RESULTS.md, eighth run).
  # A coarse level first, at twice the thesis's initial spacing, fitted mostly by its refinement (200
  # iterations on 20000 samples; the node takes about 0.6 s at 256x256x160). Where the image has little
  # texture near a smooth edge, the data fix only the edge's normal motion, and the field there is what the
  # levels extrapolate from inside: a coarse lattice extrapolates the smooth part. regbench seeds 1, 2 at
  # 128^3 and 256x256x160, mean error 0.540 / 0.455 / 0.636 / 0.803 -> 0.490 / 0.405 / 0.561 / 0.652 voxel
  # (with ffd3 smoothed, below), p95 at 256x256x160 1.604 / 2.151 -> 1.437 / 1.790; realreg case A head
  # Dice / ASSD 0.99311 / 0.545 -> 0.99323 / 0.540 mm (bench/RESULTS.md, tenth run).
  ffd0:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: affine.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 50, lambda: 10, metric: sad, support: 1, working_spacing_mm: 5, smoothing_mm: 10, refine_iterations: 200, refine_samples: 20000}}
  ffd1:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd0.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 25, lambda: 10, metric: sad, support: 1, working_spacing_mm: 2.5, smoothing_mm: 5, refine_iterations: 50}}
  ffd2:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd1.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 12.5, lambda: 10, metric: sad, support: 1, working_spacing_mm: 1.6, smoothing_mm: 2.5, refine_iterations: 20}}
  # One TRW-S iteration (a forward and a backward pass) per cycle at the finest level, not 3: more lower the
  # energy, not the error (regbench seeds 1, 2 at 128^3 and 256x256x160: mean error within 0.006 voxel;
  # realreg case A head ASSD 0.540 -> 0.528 mm), and they were a fifth of the level's time. Its images are
  # smoothed to 1.5 mm, as it fits the noise: on the phantoms it takes the SAD below the true field's and
  # raises the error (256x256x160 seed 2 after ffd2 0.617 voxel, after ffd3 0.674 unsmoothed, 0.652
  # smoothed); it stays for the head's surface (case A), where 2 mm would cost 0.02 mm of ASSD.
  ffd3:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd2.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 6.25, lambda: 10, metric: sad, support: 1, solver_iterations: 1, smoothing_mm: 1.5}}
  # The chain (an affine and 23 elementary FFDs) is sampled exactly every 3 mm and interpolated (cubic)
  # between: on the regbench 256x256x160 phantom (seed 1) at most 0.061 mm from the exact field (mean
  # 0.002, p99 0.014; `--set field.sample_spacing_mm=0`), at an eighth of its cost.
  field:  {type: transform.to_field, in: {transform: ffd3.transform, reference: fixed}, params: {sample_spacing_mm: 3}}
  dense:  {type: transform.from_field, in: {field: field.field}}   # exact at the fixed grid's voxels, one lookup each
  warp:   {type: image.warp, in: {image: moving, transform: dense.transform, reference: fixed}}
  # Folds of the field this graph outputs, at every fixed voxel by central differences (as the benchmark
  # kits score a field), rather than a second pass through the whole chain.
  folds:  {type: transform.jacobian, in: {transform: dense.transform, reference: fixed}}
outputs:
  field:     {from: field.field, path: out/field.nii.gz}
  warped:    {from: warp.warped, path: out/warped.nii.gz}
  transform: {from: ffd3.transform, path: out/transform.txt}
