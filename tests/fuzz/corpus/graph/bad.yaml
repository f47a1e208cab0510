morphflow: 1
inputs:
  a: {type: image, default: missing.nii}
nodes:
  s: {type: image.smoth, in: {image: a}, params: {sigma_mm: -1, sigma_mm: 2}}
  t: {type: image.arith, in: {a: s.smoothed, b: t.result}, params: {op: div}}
outputs:
  o: {from: t.result, path: ../../o.nii}
  o: t.result
