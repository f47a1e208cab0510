morphflow: 1
doc: >
  Patient-specific face FE mesh across modalities (thesis section 6.4, level 3): the atlas is a head CT with
  its calibrated mesh (graphs/atlas/face_atlas_ct.yaml), the patient an MR head. The patient's image is first
  denoised by the automatic MR chain (graphs/mr_denoise.yaml), then registered to the CT by the
  multi-modal chain (graphs/register_multimodal.yaml: NMI affine and three B-spline levels); the atlas mesh
  is moved by the transform, measured, repaired (skin and bone nodes slide on the surface) and measured
  again. For evaluation only, the patient's skin isosurface scores the skin nodes inside the patient image.
  Run graphs/atlas/face_atlas_ct.yaml first (it writes the default atlas_mesh).
inputs:
  atlas_image:   {type: image, doc: "atlas head CT (HU) the atlas mesh is calibrated on", default: ../../shared/data/ct/cranium_ct.nii.gz}
  atlas_mesh:    {type: mesh, doc: "calibrated atlas FE mesh, mm, with skin and bone node sets", default: atlas/out/face_atlas_ct.vtu}
  patient_image: {type: image, doc: "patient head MR (T1)", default: ../../shared/data/mr/seg3d_t1.nii.gz}
nodes:
  denoise:       {graph: mr_denoise.yaml, in: {noisy: patient_image}}
  register:      {graph: register_multimodal.yaml, in: {fixed: atlas_image, moving: denoise.denoised}}
  warp:          {type: mesh.warp, in: {mesh: atlas_mesh, transform: register.transform}, params: {outside: keep}}
  quality:       {type: mesh.quality, in: {mesh: warp.mesh, atlas: atlas_mesh}}
  repair:        {type: mesh.repair, in: {mesh: warp.mesh}, params: {surface_sets: [skin, bone]}}
  final_quality: {type: mesh.quality, in: {mesh: repair.mesh, atlas: atlas_mesh}}
  # Evaluation only: the patient's skin. The CT atlas's skin is at -300 HU, halfway between air and soft
  # tissue, so the MR skin is taken halfway too: half the image's 75th-percentile intensity (seg3d_t1 100,
  # colin27_t1 42.5; --set for another patient). A near-background level puts the skin a few mm out
  # (colin27 at 10.5: mean error 3.65 mm, signed -3.4; at 42.5: 1.57 mm, signed -0.1).
  patient_skin:  {type: image.isosurface, in: {image: patient_image}, params: {threshold: 100, sigma_mm: 1, close_at_border: false}}
  skin_error:    {type: mesh.surface_distance, in: {mesh: final_quality.mesh, surface: patient_skin.surface, within: patient_image},
                  params: {node_set: skin}}
outputs:
  patient_mesh:     {from: skin_error.mesh, path: out/face_patient_ct.vtu}
  patient_mesh_inp: {from: final_quality.mesh, path: out/face_patient_ct.inp}
  patient_mesh_feb: {from: final_quality.mesh, path: out/face_patient_ct.feb}
  jr_before_repair: {from: quality.jr_table, path: out/jr_before_repair_ct.csv}
  jr_after_repair:  {from: final_quality.jr_table, path: out/jr_after_repair_ct.csv}
  skin_error:       skin_error.stats
  warp_stats:       warp.stats
  repair_stats:     repair.stats
