morphflow: 1
doc: >
  Face atlas calibration on a head CT (thesis sections 5.2 and 6.3.1, whose atlas was a CT): as
  face_atlas.yaml, with skin and bone surfaces from CT thresholds (-300 HU and 300 HU after a 1 mm
  Gaussian), and the refinement fitting both at once (skin nodes to the skin, bone nodes to the bone).
  Bone = the model's boundary nodes within 4 mm of the bone surface that are not skin (the inner face,
  where the model attaches to the skull). The rough start is three landmark pairs set by eye on
  ../shared/data/ct/cranium_ct (nose tip, the two upper rear corners of the model). cranium_ct has no
  mandible and stops at the maxilla (S = 0 mm), so the model's lower part is outside the image; its nodes
  farther than max_distance_mm from a surface are not fitted.
inputs:
  atlas_image: {type: image, doc: "atlas head CT (HU)", default: ../../../shared/data/ct/cranium_ct.nii.gz}
  raw_mesh:    {type: mesh, doc: "the face FE model, metres", default: ../../../shared/data/mesh/face.node,
                options: {units: m}}
nodes:
  skin_surface: {type: image.isosurface, in: {image: atlas_image},
                 params: {threshold: -300, sigma_mm: 1, close_at_border: false}}
  bone_surface: {type: image.isosurface, in: {image: atlas_image},
                 params: {threshold: 300, sigma_mm: 1, close_at_border: false}}
  boundary:     {type: mesh.label_nodes, in: {mesh: raw_mesh}, params: {set: boundary, rule: boundary}}
  # Nodes 1228 (nose tip), 3291 and 7590 (upper rear corners), 0-based, -> cranium_ct points (mm, RAS).
  place:        {type: mesh.align, in: {mesh: boundary.mesh, surface: skin_surface.surface},
                 params: {set: boundary, transform: rigid, iterations: 0,
                          landmarks: [1228, 122.5, 232.6, 34.5,  3291, 38.2, 76.2, 91.6,  7590, 206.8, 76.2, 91.6]}}
  skin_rough:   {type: mesh.label_nodes, in: {mesh: place.mesh, surface: skin_surface.surface},
                 params: {set: skin, rule: near_surface, distance_mm: 5}}
  align:        {type: mesh.align, in: {mesh: skin_rough.mesh, surface: skin_surface.surface},
                 params: {set: skin, transform: affine, start: current, trim_fraction: 0.3}}
  skin:         {type: mesh.label_nodes, in: {mesh: align.mesh, surface: skin_surface.surface},
                 params: {set: skin, rule: near_surface, distance_mm: 2}}
  bone:         {type: mesh.label_nodes, in: {mesh: skin.mesh, surface: bone_surface.surface},
                 params: {set: bone, rule: near_surface, distance_mm: 4, exclude: [skin]}}
  refine:       {type: mesh.refine_to_surface, in: {mesh: bone.mesh, surface: skin_surface.surface, surface2: bone_surface.surface},
                 params: {set: skin, set2: bone, spacing_mm: 25, levels: 3, ffds_per_level: 3, iterations: 20,
                          max_distance_mm: 5, smoothness: 3}}
  refined_quality: {type: mesh.quality, in: {mesh: refine.mesh, atlas: raw_mesh}}
  repair:       {type: mesh.repair, in: {mesh: refine.mesh}, params: {surface_sets: [skin, bone]}}
  quality:      {type: mesh.quality, in: {mesh: repair.mesh, atlas: raw_mesh}}
outputs:
  atlas_mesh:     {from: quality.mesh, path: out/face_atlas_ct.vtu}
  skin:           {from: skin_surface.surface, path: out/cranium_skin.vtp}
  bone:           {from: bone_surface.surface, path: out/cranium_bone.vtp}
  surface_errors: {from: refine.errors, path: out/surface_errors_ct.csv}
  jr_table:       {from: quality.jr_table, path: out/jr_table_ct.csv}
  align_stats:    align.stats
  quality_stats:  quality.stats
