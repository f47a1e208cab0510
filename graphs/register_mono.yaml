morphflow: 1
doc: >
  Mono-modal registration of a patient image (moving) to the atlas image (fixed), thesis section 4.3 with
  the face-case settings of chapter 6 (SAD, 25 mm initial control spacing, 3 levels of 5 cycles): the
  moving image's intensities are matched to the fixed image's first (two MR scanners), then an affine on a
  3-level pyramid, then three B-spline levels whose spacing halves. lambda is 20, not the thesis's 200: our
  pairwise term is lambda |u_p - u_q|^2 / spacing^2 against the window's mean absolute difference, and 200
  over-smooths (realreg case A, seg3d_t1 -> colin27 at 0.8 mm: head Dice 0.987 / ASSD 0.90 mm at 200,
  0.993 / 0.55 mm at 20; the regbench phantom: 1.35 / 0.92 voxel mean error). --set ffdN.lambda=200 for
  the thesis's. The total transform maps
  atlas points to patient points; `field` is its displacement on the atlas grid (transformix convention).
inputs:
  fixed:  {type: image, doc: "atlas image (the transform's domain)", default: ../../shared/data/mr/colin27_t1.nii.gz}
  moving: {type: image, doc: "patient image", default: ../../shared/data/mr/seg3d_t1.nii.gz}
  fixed_mask: {type: image, optional: true, doc: "where the metric counts on the atlas (above 0.5), e.g. the head; default: everywhere"}
nodes:
  match:  {type: image.match_intensity, in: {moving: moving, fixed: fixed}}
  affine: {type: register.affine, in: {fixed: fixed, moving: match.matched, fixed_mask: fixed_mask}, params: {transform: affine, metric: sad}}
  # The two coarser levels end with a continuous refinement of their energy (20 L-BFGS-B iterations on one
  # more elementary FFD, docs/registration.md): the labellings' axis moves leave it short of its minimum.
  # regbench seeds 1, 2 at 128^3 and 256x256x160: mean error 0.865 / 0.910 / 0.982 / 1.180 -> 0.732 /
  # 0.634 / 0.841 / 0.997 voxel, for 0.15-0.6 s; realreg case A head Dice / ASSD unchanged (0.9931 /
  # 0.534 -> 0.9930 / 0.540 mm; with the fourth level of register_mono_fine 0.9943 / 0.445 -> 0.99425 / 0.450).
  ffd1:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: affine.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 25, lambda: 20, metric: sad, refine_iterations: 20}}
  ffd2:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd1.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 12.5, lambda: 20, metric: sad, refine_iterations: 20}}
  # One TRW-S iteration (a forward and a backward pass) per cycle at the finest level, not 3: more lower the
  # energy, not the error (regbench seeds 1, 2 at 128^3 and 256x256x160: mean error within 0.006 voxel;
  # realreg case A head ASSD 0.540 -> 0.528 mm), and they were a fifth of the level's time.
  ffd3:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd2.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 6.25, lambda: 20, metric: sad, solver_iterations: 1}}
  # The 16-element chain is sampled exactly every 3 mm and interpolated (cubic) between: on the regbench
  # 256x256x160 phantom at most 0.035 mm from the exact field, at an eighth of its cost.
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
