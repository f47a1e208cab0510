morphflow: 1
doc: >
  register_multimodal.yaml's chain (NMI: the affine, then B-spline levels at 40, 20 and 10 mm) with two
  finer levels scored by pointwise MI (`metric: mi`, the level's global 64-bin joint histogram): 5 mm,
  then 2.5 mm, both on a 1 mm grid with lambda 2. The head's surface in finer detail, in about 2.5x the
  time (realreg case A, seg3d_t1 -> colin27 at 0.8 mm: head Dice / ASSD 0.99435 / 0.447 mm against 0.98648 /
  0.975 with three levels; case D, same-subject T2 -> T1, identity truth: mean |u| in the brain 0.480 mm
  against 0.318). Lambda trades the two: lower, case A's surface is closer and case D moves more
  (bench/RESULTS.md, ninth run).
inputs:
  fixed:  {type: image, doc: "atlas image (the transform's domain)", default: ../../shared/data/mr/stroke_t1.nii.gz}
  moving: {type: image, doc: "patient image", default: ../../shared/data/mr/stroke_t2.nii.gz}
  fixed_mask: {type: image, optional: true, doc: "where the metric counts on the atlas (above 0.5), e.g. the head; default: everywhere"}
nodes:
  affine: {type: register.affine, in: {fixed: fixed, moving: moving, fixed_mask: fixed_mask}, params: {transform: affine, metric: nmi}}
  ffd1:   {type: register.ffd_level, in: {fixed: fixed, moving: moving, init: affine.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 40, lambda: 5, metric: nmi}}
  ffd2:   {type: register.ffd_level, in: {fixed: fixed, moving: moving, init: ffd1.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 20, lambda: 5, metric: nmi}}
  # One TRW-S iteration per cycle at the finest level, as in register_mono (case D: mean |u| in the brain
  # 0.310 -> 0.318 mm; case A head Dice 0.9848 -> 0.9859).
  ffd3:   {type: register.ffd_level, in: {fixed: fixed, moving: moving, init: ffd2.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 10, lambda: 5, metric: nmi, solver_iterations: 1}}
  # Pointwise MI rather than window NMI at the fine levels: a 16-bin histogram of one 5 mm cell's voxels is
  # mostly empty bins, while the global table scores each voxel by the whole image's statistics, on the
  # separable path at SAD's cost. Support 1: a point on the skin sees the texture beside it.
  ffd4:   {type: register.ffd_level, in: {fixed: fixed, moving: moving, init: ffd3.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 5, lambda: 2, metric: mi, support: 1, working_spacing_mm: 1, solver_iterations: 1}}
  ffd5:   {type: register.ffd_level, in: {fixed: fixed, moving: moving, init: ffd4.transform, fixed_mask: fixed_mask},
           params: {spacing_mm: 2.5, lambda: 2, metric: mi, support: 1, working_spacing_mm: 1, labels: 2, solver_iterations: 1}}
  # The 26-element chain is sampled exactly every 3 mm and interpolated (cubic) between, as in
  # register_mono and register_mono_fine.
  field:  {type: transform.to_field, in: {transform: ffd5.transform, reference: fixed}, params: {sample_spacing_mm: 3}}
  dense:  {type: transform.from_field, in: {field: field.field}}   # exact at the fixed grid's voxels, one lookup each
  warp:   {type: image.warp, in: {image: moving, transform: dense.transform, reference: fixed}}
  # Folds of the field this graph outputs, at every fixed voxel by central differences (as the benchmark
  # kits score a field), rather than a second pass through the whole chain.
  folds:  {type: transform.jacobian, in: {transform: dense.transform, reference: fixed}}
outputs:
  field:     {from: field.field, path: out/field.nii.gz}
  warped:    {from: warp.warped, path: out/warped.nii.gz}
  transform: {from: ffd5.transform, path: out/transform.txt}
