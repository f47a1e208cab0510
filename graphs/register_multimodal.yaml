morphflow: 1
doc: >
  Multi-modal registration of a patient image (moving) to the atlas image (fixed), thesis section 4.3 with
  the face-case settings of chapter 6 (NMI with 64 bins, 40 mm initial control spacing, 3 levels of 5
  cycles; CT <-> MR): an affine on a 3-level pyramid, then three B-spline levels whose spacing halves; no
  intensity matching, as NMI needs none. lambda is 5, not the thesis's 0.1: our pairwise term is
  lambda |u_p - u_q|^2 / spacing^2 against NMI costs near -1.2, where 0.1 regularises nothing (same-subject
  T2 -> T1, identity truth: mean |u| in the brain 0.99 mm at 0.1, 0.30 mm at 5). The total transform maps atlas points to patient points; `field` is its displacement on the atlas grid (transformix convention).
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
  # The 16-element chain is sampled exactly every 3 mm and interpolated (cubic) between, as in
  # register_mono (whose 6.25 mm chain it leaves within 0.035 mm of the exact field; this one is smoother).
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
