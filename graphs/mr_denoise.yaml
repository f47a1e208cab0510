morphflow: 1
doc: >
  Automatic MR denoising (thesis chapter 3). FCM_S gives a pseudo ground truth and the background, Nowak's
  estimator the Rician noise sd, and the (lambda0, sigma0) of the Catte-regularised Weickert diffusion are
  optimised on a synthetic model made of the two; the image is then diffused, bias-corrected, and
  median-filtered where SURE on the image itself says the median helps. Nothing in it is tuned to one image,
  so it runs unchanged on any T1 volume or slice. The chosen sigma, lambda0 and sigma0 are in the report;
  the method, its departures from the thesis and their measurements are in docs/denoising.md (--set
  ad.scheme=explicit --set ad.m=4 --set ad.beta_mm2=10, and the same on opt, give the thesis's filter;
  --set opt.refine_evaluations=0 keeps the model's optimum, as the thesis).
inputs:
  noisy: {type: image, doc: "T1-weighted magnitude MR image (2D slice or 3D volume) with Rician noise",
          default: ../../shared/data/mr/colin27_t1.nii.gz}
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
