morphflow: 1
doc: >
  The cohort and report tests' graph (the demo of stop 14): smooths a fixed and a moving image, measures
  how different they are, and summarises each. A moving image on another grid makes image.arith fail,
  which is how the tests break one subject.
inputs:
  fixed:  {type: image, doc: "undeformed phantom (the atlas)"}
  moving: {type: image, doc: "deformed phantom (the patient)"}
nodes:
  smooth_fixed:  {type: image.smooth, in: {image: fixed}, params: {sigma_mm: 2.0}}
  smooth_moving: {type: image.smooth, in: {image: moving}, params: {sigma_mm: 2.0}}
  difference:    {type: image.arith, in: {a: smooth_fixed.smoothed, b: smooth_moving.smoothed}, params: {op: abs_diff}}
  misfit:        {type: image.stats, in: {image: difference.result}}
  fixed_stats:   {type: image.stats, in: {image: fixed}}
  moving_stats:  {type: image.stats, in: {image: moving}}
outputs:
  difference: {from: difference.result, path: outputs/difference.nii.gz}
  misfit:     {from: misfit.stats}
