morphflow: 1
doc: >
  Level-1 routine (thesis section 6.2): the atlas FE mesh and the patient's segmented surface are voxelised
  to synthetic images on one grid (1 mm, 3x3x3 Gaussian anti-aliasing), the patient image is registered to
  the atlas image (affine, then three B-spline levels of 20, 10 and 5 mm, SAD), and the atlas mesh is
  warped onto the patient, measured, repaired and measured again. truth_mesh (the atlas mesh moved by the
  true map) is used for evaluation only, never for the morphing. The registration is register_mono.yaml's
  without its intensity matching (the synthetic images already share one 0..1 scale, and matching
  percentiles of a binary image is undefined), without the 50 mm level it gained later (not tried here)
  and with lambda 1 instead of 10: SAD between 0..1 images is about 1/100 of that between MR scans, so 10
  leaves the B-spline levels still (docs/routines.md).
inputs:
  atlas_mesh:      {type: mesh, default: inputs/atlas_mesh.vtu, doc: "atlas volume mesh, world mm"}
  patient_surface: {type: surface, default: inputs/patient_surface.vtp, doc: "closed surface of the patient's organ, world mm"}
  truth_mesh:      {type: mesh, default: inputs/truth_mesh.vtu, doc: "evaluation only: the atlas mesh moved by the true map"}
nodes:
  atlas:         {type: mesh.label_nodes, in: {mesh: atlas_mesh}, params: {set: surface, rule: boundary}}
  # the patient's organ must lie inside the atlas grid: 12 mm of background around the atlas mesh
  atlas_image:   {type: mesh.voxelize, in: {mesh: atlas.mesh}, params: {spacing_mm: 1, margin_mm: 12}}
  patient_image: {type: mesh.voxelize, in: {surface: patient_surface, reference: atlas_image.image}}
  affine: {type: register.affine, in: {fixed: atlas_image.image, moving: patient_image.image},
           params: {transform: affine, metric: sad}}
  # As in register_mono, the two coarser levels end with a continuous refinement (the built-in demo's node
  # error against the known truth: 0.597 -> 0.540 mm mean, surface error 0.088 -> 0.069 mm).
  ffd1:   {type: register.ffd_level, in: {fixed: atlas_image.image, moving: patient_image.image, init: affine.transform},
           params: {spacing_mm: 20, lambda: 1, metric: sad, refine_iterations: 20}}
  ffd2:   {type: register.ffd_level, in: {fixed: atlas_image.image, moving: patient_image.image, init: ffd1.transform},
           params: {spacing_mm: 10, lambda: 1, metric: sad, refine_iterations: 20}}
  ffd3:   {type: register.ffd_level, in: {fixed: atlas_image.image, moving: patient_image.image, init: ffd2.transform},
           params: {spacing_mm: 5, lambda: 1, metric: sad}}
  folds:  {type: transform.jacobian, in: {transform: ffd3.transform, reference: atlas_image.image}, params: {sample_spacing_mm: 2}}
  warp:           {type: mesh.warp, in: {mesh: atlas.mesh, transform: ffd3.transform}}
  atlas_quality:  {type: mesh.quality, in: {mesh: atlas.mesh}}
  warped_quality: {type: mesh.quality, in: {mesh: warp.mesh, atlas: atlas.mesh}}
  repair:         {type: mesh.repair, in: {mesh: warp.mesh}, params: {surface_sets: [surface]}}
  quality:        {type: mesh.quality, in: {mesh: repair.mesh, atlas: atlas.mesh}}
  node_error:     {type: mesh.node_distance, in: {mesh: quality.mesh, reference: truth_mesh}}
  surface_error:  {type: mesh.surface_distance, in: {mesh: node_error.mesh, surface: patient_surface},
                   params: {node_set: surface, array: surface_error}}
outputs:
  patient_mesh:     {from: surface_error.mesh, path: outputs/patient_mesh.vtu}   # JR, q, node and surface error for ParaView
  patient_mesh_inp: {from: repair.mesh, path: outputs/patient_mesh.inp}
  patient_mesh_feb: {from: repair.mesh, path: outputs/patient_mesh.feb}
  atlas_image:      {from: atlas_image.image, path: outputs/atlas_image.mha}
  patient_image:    {from: patient_image.image, path: outputs/patient_image.mha}
  warped_patient:   {from: ffd3.warped, path: outputs/warped_patient_image.mha}
  atlas_jr:         atlas_quality.jr_table
  jr_before_repair: warped_quality.jr_table
  jr_after_repair:  quality.jr_table
  node_error:       node_error.stats
  surface_error:    surface_error.stats
