morphflow: 1
doc: >
  Patient-specific face FE mesh from a patient's T1 MR, without segmenting it (thesis section 6.3, level 2):
  the patient is registered to the atlas image by the mono-modal chain (graphs/register_mono.yaml: intensity
  matching, affine, three B-spline FFD levels), the calibrated atlas mesh (graphs/atlas/face_atlas.yaml) is
  moved by the resulting transform (exact chain at every node; nodes outside the atlas image, where colin27
  cuts the face, keep the chain's value there and are counted), then its quality is measured, its few bad
  elements repaired (skin nodes slide on the skin) and measured again. For evaluation only, the patient's
  skin isosurface gives the distance of the patient mesh's skin nodes to the skin (inside the patient image);
  the morphing never sees it. Run graphs/atlas/face_atlas.yaml first (it writes the default atlas_mesh).
inputs:
  atlas_image:   {type: image, doc: "atlas head MR (T1) the atlas mesh is calibrated on", default: ../../shared/data/mr/colin27_t1.nii.gz}
  atlas_mesh:    {type: mesh, doc: "calibrated atlas FE mesh, mm, with a skin node set", default: atlas/out/face_atlas.vtu}
  patient_image: {type: image, doc: "patient head MR (T1)", default: ../../shared/data/mr/seg3d_t1.nii.gz}
nodes:
  # lambda 80, not register_mono's 10: a mesh needs a smoother field than an image overlap does. On
  # seg3d_t1 / icbm152ext at 20 the JR 0.6-0.8 bin lost 3.9 / 2.7 points against the atlas; at 80 every
  # bin is within 1.8 / 1.2 points and the skin error is 0.43 / 0.89 mm (0.37 / 0.77 at 20). Without
  # register_mono's continuous refinements, for the same reason: with them (bench/mesh/face_mono.sh,
  # 2026-12-24) seg3d_t1's skin error is 0.39 mm but its 0.6-0.8 bin 2.5 points below the atlas's (2.0 without).
  # And register_mono's levels as they were before its eighth run (support 0.5, the data cost on grids at
  # spacing / 5, smoothed to them): with its present ones that bin is 2.35 points below (skin error 0.421 mm).
  # Its coarse first level (ffd0) stays, refinement included, at lambda 80: seg3d_t1 / icbm152ext skin error
  # 0.420 / 0.897 -> 0.423 / 0.866 mm, every JR bin still within 2 points of the atlas's (bench/RESULTS.md,
  # tenth run). ffd3 is not smoothed either.
  register:      {graph: register_mono.yaml, in: {fixed: atlas_image, moving: patient_image},
                  params: {"ffd0.lambda": 80, "ffd1.lambda": 80, "ffd2.lambda": 80, "ffd3.lambda": 80, "ffd1.refine_iterations": 0, "ffd2.refine_iterations": 0,
                           "ffd1.support": 0.5, "ffd2.support": 0.5, "ffd3.support": 0.5, "ffd1.working_spacing_mm": 0,
                           "ffd2.working_spacing_mm": 0, "ffd1.smoothing_mm": 0, "ffd2.smoothing_mm": 0, "ffd3.smoothing_mm": 0}}
  warp:          {type: mesh.warp, in: {mesh: atlas_mesh, transform: register.transform}, params: {outside: keep}}
  quality:       {type: mesh.quality, in: {mesh: warp.mesh, atlas: atlas_mesh}}
  repair:        {type: mesh.repair, in: {mesh: warp.mesh}, params: {surface_sets: [skin]}}
  final_quality: {type: mesh.quality, in: {mesh: repair.mesh, atlas: atlas_mesh}}
  # Evaluation only: the patient's skin (threshold for seg3d_t1's 0..512 range; --set for another patient).
  patient_skin:  {type: image.isosurface, in: {image: patient_image}, params: {threshold: 45, sigma_mm: 1, close_at_border: false}}
  skin_error:    {type: mesh.surface_distance, in: {mesh: final_quality.mesh, surface: patient_skin.surface, within: patient_image},
                  params: {node_set: skin}}
outputs:
  patient_mesh:     {from: skin_error.mesh, path: out/face_patient.vtu}
  patient_mesh_inp: {from: final_quality.mesh, path: out/face_patient.inp}
  patient_mesh_feb: {from: final_quality.mesh, path: out/face_patient.feb}
  jr_before_repair: {from: quality.jr_table, path: out/jr_before_repair.csv}
  jr_after_repair:  {from: final_quality.jr_table, path: out/jr_after_repair.csv}
  skin_error:       skin_error.stats
  warp_stats:       warp.stats
  repair_stats:     repair.stats
