morphflow: 1
doc: >
  Face atlas calibration (thesis chapter 5 and section 6.3.1): the ArtiSynth face FE model (metres, its own
  frame: x posterior, y lateral, z superior) is placed on an atlas head image by a rough start given as
  three landmark pairs (nose tip and the two upper rear corners of the model, placed by eye on colin27),
  aligned by similarity ICP of its skin nodes onto the image's skin isosurface, and refined by the
  point-to-surface B-spline FFD fit of chapter 5 (3 levels from 25 mm x 3 FFDs x 20 L-BFGS-B iterations).
  Skin = the model's boundary nodes within 2 mm of the skin surface after alignment; bone = the other
  boundary nodes (the inner face, where the model attaches to the skull, and its rim): an MR atlas has no
  bone surface to fit them to. colin27's field of view cuts the face in front (y = +91 mm) and below
  (z = -71 mm), so the skin surface is left open there and nodes farther than max_distance_mm from it
  are not fitted (they follow the FFDs).
inputs:
  atlas_image: {type: image, doc: "atlas head MR (T1)", default: ../../../shared/data/mr/colin27_t1.nii.gz}
  raw_mesh:    {type: mesh, doc: "the face FE model, metres", default: ../../../shared/data/mesh/face.node,
                options: {units: m}}
nodes:
  skin_surface: {type: image.isosurface, in: {image: atlas_image},
                 params: {threshold: 10.5, sigma_mm: 1, close_at_border: false}}
  boundary:     {type: mesh.label_nodes, in: {mesh: raw_mesh}, params: {set: boundary, rule: boundary}}
  # The rough start: mesh node -> colin27 point (mm, RAS). Nodes 1228 (nose tip), 3291 and 7590 (0-based) (upper
  # rear corners); ICP does the rest.
  place:        {type: mesh.align, in: {mesh: boundary.mesh, surface: skin_surface.surface},
                 params: {set: boundary, transform: rigid, iterations: 0,
                          landmarks: [1228, 0, 102.2, -9.7,  3291, -84.3, -54.2, 47.4,  7590, 84.3, -54.2, 47.4]}}
  skin_rough:   {type: mesh.label_nodes, in: {mesh: place.mesh, surface: skin_surface.surface},
                 params: {set: skin, rule: near_surface, distance_mm: 5}}
  align:        {type: mesh.align, in: {mesh: skin_rough.mesh, surface: skin_surface.surface},
                 params: {set: skin, transform: affine, start: current, trim_fraction: 0.3}}
  skin:         {type: mesh.label_nodes, in: {mesh: align.mesh, surface: skin_surface.surface},
                 params: {set: skin, rule: near_surface, distance_mm: 2}}
  bone:         {type: mesh.label_nodes, in: {mesh: skin.mesh}, params: {set: bone, rule: boundary, exclude: [skin]}}
  refine:       {type: mesh.refine_to_surface, in: {mesh: bone.mesh, surface: skin_surface.surface},
                 params: {set: skin, spacing_mm: 25, levels: 3, ffds_per_level: 3, iterations: 20, max_distance_mm: 5,
                          smoothness: 3}}
  refined_quality: {type: mesh.quality, in: {mesh: refine.mesh, atlas: raw_mesh}}
  repair:       {type: mesh.repair, in: {mesh: refine.mesh}, params: {surface_sets: [skin]}}
  quality:      {type: mesh.quality, in: {mesh: repair.mesh, atlas: raw_mesh}}
outputs:
  atlas_mesh:     {from: quality.mesh, path: out/face_atlas.vtu}
  skin:           {from: skin_surface.surface, path: out/colin27_skin.vtp}
  surface_errors: {from: refine.errors, path: out/surface_errors.csv}
  jr_table:       {from: quality.jr_table, path: out/jr_table.csv}
  align_stats:    align.stats
  quality_stats:  quality.stats
