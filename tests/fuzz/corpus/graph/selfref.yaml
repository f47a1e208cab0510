morphflow: 1
inputs:
  image: {type: image, default: image.nii.gz}
nodes:
  again: {graph: graph.yaml, in: {image: image}}
outputs:
  out: again.out
