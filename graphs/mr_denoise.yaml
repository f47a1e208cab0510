morphflow: 1
doc: >
  Automatic MR denoising (thesis chapter 3). FCM_S pre-classification gives a piecewise-constant pseudo
  ground truth and the background; Nowak's estimator gives the Rician noise sd; Rician noise of that sd on
  the pseudo ground truth makes a synthetic model on which (lambda0, sigma0) of the Catte-regularised
  Weickert diffusion are optimised; the noisy image is then diffused with them, bias-corrected, and
  median-filtered when sigma > 5. Nothing in it is tuned to one image (the FCM prototypes are spread over
  the image's own intensity range), so it runs unchanged on any T1 volume or slice; images whose
  background was zeroed (masked, skull-stripped) get their noise level from the tissue instead. Three
  departures from the thesis, all measured in bench/RESULTS.md: the diffusion takes semi-implicit AOS
  steps of 5 mm^2 with Weickert's m = 1 and a constant Catte sigma (node defaults: 3x faster than
  explicit steps, and a lower MSE; --set ad.scheme=explicit --set ad.m=4 --set ad.beta=10, and the same
  on opt, give the thesis's filter); the optimiser scores the whole chain including the median
  (median_threshold: 5; the diffusion alone when, near the threshold, the median cannot beat no
  filtering on the model); and a volume is optimised on a centred 48^3 sub-volume rather than one axial
  slice, because parameters tuned in 2D under-smooth in 3D (a 2D input is optimised whole). The chosen
  sigma, lambda0 and sigma0 are in the report. Beyond the thesis: the final 3^d median is kept only when
  it lowers the MSE on the image itself, as estimated by Monte-Carlo SURE (the optimiser scores both
  chains, each with its own optimum, and binds median.apply): the median erases anatomy finer than its
  window, so it is right for colin27 at 1 mm and wrong for icbm152 at 1.6 mm, which the piecewise-constant
  model cannot tell apart; and where the voxels above 3 sigma are at least 95% of the object (low noise),
  (lambda0, sigma0) are refined from the model's optimum by the same SURE on a centred 96^3 cube of the
  image, because the model lacks the anatomy's texture (--set opt.refine_evaluations=0 keeps the model's
  optimum, as the thesis).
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
