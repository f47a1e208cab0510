morphflow: 1
doc: >
  Denoiser ablation (thesis 3.4.1.2, Table 3.1): a noise-free image gets Rician noise of a known sd, then
  every denoiser runs as a variant of the node `den` on the same synthetic noisy image (computed once and
  shared through the cache) and eval.image_similarity scores it against the ground truth; the variants'
  metrics form one comparison table. The base variant is the automatic AD chain (AADM); the rivals swap
  `den` and, being biased or unbiased on their own, switch the AD chain's bias correction and median off
  (noise_sigma: 0). Every method is given the same estimated noise level as AADM. Set the noise with
  --set noisy.sigma=15.
inputs:
  truth: {type: image, doc: "noise-free image, e.g. an 8-bit T1 such as colin27",
          default: ../../../shared/data/mr/colin27_t1.nii.gz}
nodes:
  noisy:  {type: denoise.synthetic_model, in: {image: truth}, params: {sigma: 15, seed: 2015}}
  fcm:    {type: denoise.fcm_classify, in: {image: noisy.noisy}, params: {classes: 5, nu: 0.7}}
  sigma:  {type: denoise.noise_estimate, in: {image: noisy.noisy, labels: fcm.labels}}
  model:  {type: denoise.synthetic_model, in: {image: fcm.pseudo_truth},
           params: {sigma: {from: sigma.noise, key: sigma}, seed: 1}}
  opt:    {type: denoise.optimise_parameters, in: {noisy: model.noisy, truth: fcm.pseudo_truth},
           params: {noise_sigma: {from: sigma.noise, key: sigma}, region: subvolume, subvolume_vox: 48, grid_points: 5,
                      median_threshold: 5}}
  den:    {type: denoise.anisotropic_diffusion, in: {image: noisy.noisy},
           params: {lambda0: {from: opt.params, key: lambda0}, sigma0_mm: {from: opt.params, key: sigma0}}}
  unbias: {type: denoise.bias_correct, in: {image: den.denoised},
           params: {noise_sigma: {from: sigma.noise, key: sigma}}}
  median: {type: filter.median, in: {image: unbias.corrected},
           params: {threshold: 5, noise_sigma: {from: sigma.noise, key: sigma}}}
  score:  {type: eval.image_similarity, in: {image: median.filtered, reference: truth},
           params: {peak: 255, mask_threshold: 10}}
outputs:
  metrics: {from: score.metrics}
better: {psnr: higher, psnr_masked: higher, ssim: higher, ssim_masked: higher, qilv: higher, qilv_masked: higher,
         mse: lower, mse_masked: lower}
variants:
  aadm_no_median: {median: {params: {noise_sigma: 0}}}
  gaussian: {den: {type: denoise.gaussian, params: {sigma_mm: 1.0}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
  adpm:     {den: {type: denoise.perona_malik, params: {rule: adpm}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
  adbl:     {den: {type: denoise.perona_malik, params: {rule: adbl, noise_sigma: {from: sigma.noise, key: sigma}}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
  lmmse:    {den: {type: denoise.lmmse, params: {radius_vox: 2}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
  # NLM at 7^d search / 3^d patches keeps a 3D volume to minutes; the thesis's 2D setting is 11^2 / 5^2
  # (search_radius_vox: 5, patch_radius_vox: 2, the node's defaults).
  nlm:      {den: {type: denoise.nlm, params: {noise_sigma: {from: sigma.noise, key: sigma},
                                               search_radius_vox: 3, patch_radius_vox: 1}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
  unlm:     {den: {type: denoise.nlm, params: {unbiased: true, noise_sigma: {from: sigma.noise, key: sigma},
                                               search_radius_vox: 3, patch_radius_vox: 1}},
             unbias: {params: {noise_sigma: 0}}, median: {params: {noise_sigma: 0}}}
