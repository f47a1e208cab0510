morphflow: 1
inputs:
  fixed:  {type: image, default: image.nii.gz, doc: "atlas"}
  moving: {type: image, default: image.nii.gz, options: {scale: "1000"}}
nodes:
  smooth: {type: image.smooth, in: {image: moving}, params: {sigma_mm: 2.0}}
  diff:   {type: image.arith, in: {a: fixed, b: smooth.smoothed}, params: {op: abs_diff}}
  sub:    {graph: sub.yaml, in: {image: diff.result}, params: {"smooth.sigma_mm": 3}}
  misfit: {type: image.stats, in: {image: sub.smoothed}}
outputs:
  diff:  {from: diff.result, path: out/diff.nii.gz}
  stats: {from: sub.stats}
