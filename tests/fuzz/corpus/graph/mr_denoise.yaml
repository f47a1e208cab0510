morphflow: 1
inputs:
  noisy: {type: image, doc: "T1-weighted magnitude MR image (2D slice or 3D volume) with Rician noise",
          default: image.nii.gz}
nodes:
  fcm:      {type: denoise.fcm_classify, in: {image: noisy}, params: {classes: 5, nu: 0.7}}
  sigma:    {type: denoise.noise_estimate, in: {image: noisy, labels: fcm.labels},
             params: {zero_background: tissue}}
  model:    {type: denoise.synthetic_model, in: {image: fcm.pseudo_truth},
             params: {sigma: {from: sigma.noise, key: sigma}, seed: 1}}
  opt:      {type: denoise.optimise_parameters, in: {noisy: model.noisy, truth: fcm.pseudo_truth, image: noisy},
             params: {noise_sigma: {from: sigma.noise, key: sigma}, region: subvolume, subvolume_vox: 48, grid_points: 5,
                      median_threshold: 5}}
  ad:       {type: denoise.anisotropic_diffusion, in: {image: noisy},
             params: {lambda0: {from: opt.params, key: lambda0}, sigma0_mm: {from: opt.params, key: sigma0}}}
  unbias:   {type: denoise.bias_correct, in: {image: ad.denoised},
             params: {noise_sigma: {from: sigma.noise, key: sigma}}}
  median:   {type: filter.median, in: {image: unbias.corrected},
             params: {threshold: 5, noise_sigma: {from: sigma.noise, key: sigma},
                      apply: {from: opt.params, key: median}}}
outputs:
  denoised: {from: median.filtered, path: out/denoised.nii.gz}
  noise:    {from: sigma.noise}
  params:   {from: opt.params}
