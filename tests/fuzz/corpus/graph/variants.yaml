morphflow: 1
inputs:
  noisy: {type: image, default: image.nii.gz}
nodes:
  sigma:  {type: denoise.noise_estimate, in: {image: noisy}}
  den:    {type: denoise.anisotropic_diffusion, in: {image: noisy}, params: {lambda0: 2, sigma0_mm: 1}}
  unbias: {type: denoise.bias_correct, in: {image: den.denoised}, params: {noise_sigma: {from: sigma.noise, key: sigma}}}
  median: {type: filter.median, in: {image: unbias.corrected}, params: {threshold: 5, noise_sigma: {from: sigma.noise}}}
outputs:
  denoised: {from: median.filtered, path: out/denoised.nii.gz}
variants:
  nlm:      {den: {type: denoise.nlm, params: {noise_sigma: {from: sigma.noise, key: sigma}, search_radius_vox: 3, patch_radius_vox: 1}},
             unbias: {params: {noise_sigma: 0}}}
  gaussian: {den: {type: denoise.gaussian, params: {sigma_mm: 1}}}
  lmmse:    {den: {type: denoise.lmmse}, median: {params: {noise_sigma: 0}}}
