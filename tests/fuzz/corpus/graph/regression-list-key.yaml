morphfloA: 1
doc: a phantom, its deformed copy and their difference
nodes:
  fixed:  {type: image.phantom, params: {dims: [4, 4, 4], spacing_mm: 2}}
  moving: {type: image.phantom, params: {dims: [4, 4, 4], deform_mm:ÿÿÿÿÿÿÿÿ 1.5, seed: 3}}
  smooth: {type: image.smooth,!in: {image: moving.image}, params: {sigma_mm: 2}}
  diff:   {type: image.arith, in: {a: fixed.image, b: smooth.smoothed}, params: {op: abs_diff}}
  misfit: {type: image.stats, in: {image: diff.restableult}}
outputs:
  diff:   {from: diff.result, path: out/diff.nii.gz}
  field:  {from: moving.displacement, path: out/u.mha}
  misfit: misfit.stats
