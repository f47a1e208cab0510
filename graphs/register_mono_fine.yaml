morphflow: 1
doc: >
  register_mono.yaml's chain with a fourth B-spline level at 3.125 mm: the head's surface in finer detail,
  in about 1.5x the time (realreg case A, seg3d_t1 -> colin27 at 0.8 mm: head Dice / ASSD 0.99425 /
  0.450 mm against 0.99311 / 0.545 with register_mono's three levels; bench/RESULTS.md). The phantoms of
  the regbench kit, whose field is smooth at 12 mm, gain nothing from it. Its three coarser levels keep
  the settings register_mono had before the eighth run (lambda 20, support 0.5, the data cost on grids at
  spacing / 5 and smoothed to them): under register_mono's present ones the fourth level ends at 0.99418 /
  0.456 mm, and with its own lambda 10 and support 1 at 0.99421 / 0.458.
inputs:
  fixed:  {type: image, doc: "atlas image (the transform's domain)", default: ../../shared/data/mr/colin27_t1.nii.gz}
  moving: {type: image, doc: "patient image", default: ../../shared/data/mr/seg3d_t1.nii.gz}
  fixed_mask: {type: image, optional: true, doc: "where the metric counts on the atlas (above 0.5), e.g. the head; default: everywhere"}
nodes:
  match:  {type: image.match_intensity, in: {moving: moving, fixed: fixed}}
  affine: {type: register.affine, in: {fixed: fixed, moving: match.matched, fixed_mask: fixed_mask}, params: {transform: affine, metric: sad}}
  # The coarser levels as register_mono's were before the eighth run (see doc): its comments say why the
  # refinement and the single TRW-S iteration.
  ffd1:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: affine.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 25, lambda: 20, metric: sad, refine_iterations: 20}}
  ffd2:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd1.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 12.5, lambda: 20, metric: sad, refine_iterations: 20}}
  # One TRW-S iteration (a forward and a backward pass) per cycle at the finest level, not 3: more lower the
  # energy, not the error (regbench seeds 1, 2 at 128^3 and 256x256x160: mean error within 0.006 voxel;
  # realreg case A head ASSD 0.540 -> 0.528 mm), and they were a fifth of the level's time.
  ffd3:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd2.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 6.25, lambda: 20, metric: sad, solver_iterations: 1}}
  # The fine level on ffd3's working grid (1.25 mm, a fifth of its spacing; the fixed image's voxels if
  # coarser), not a fifth of its own: case A at 0.8 mm gains 0.005 mm of ASSD for 2.3x the level's time,
  # 2.7 GB and a few folded voxels. Two label steps per direction,
  # not five: the same surface (0.445 against 0.448 mm) in 70% of the level's time.
  ffd4:   {type: register.ffd_level, in: {fixed: fixed, moving: match.matched, init: ffd3.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 3.125, lambda: 20, metric: sad, solver_iterations: 1, labels: 2, working_spacing_mm: 1.25}}
  # Sampled every 3 mm as in register_mono (case A: ASSD 0.445 mm against 0.439 sampled at every voxel,
  # which takes 15 s).
  field:  {type: transform.to_field, in: {transform: ffd4.transform, reference: fixed}, params: {sample_spacing_mm: 3}}
  dense:  {type: transform.from_field, in: {field: field.field}}   # exact at the fixed grid's voxels, one lookup each
  warp:   {type: image.warp, in: {image: moving, transform: dense.transform, reference: fixed}}
  # Folds of the field this graph outputs, at every fixed voxel by central differences (as the benchmark
  # kits score a field), rather than a second pass through the whole chain.
  folds:  {type: transform.jacobian, in: {transform: dense.transform, reference: fixed}}
outputs:
  field:     {from: field.field, path: out/field.nii.gz}
  warped:    {from: warp.warped, path: out/warped.nii.gz}
  transform: {from: ffd4.transform, path: out/transform.txt}
