morphflow: 1
inputs:
  image: {type: image}
nodes:
  smooth: {type: image.smooth, in: {image: image}, params: {sigma_mm: 1}}
  stats:  {type: image.stats, in: {image: smooth.smoothed}}
outputs:
  smoothed: smooth.smoothed
  stats:    stats.stats
