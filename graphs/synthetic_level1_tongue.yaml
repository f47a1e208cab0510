morphflow: 1
doc: >
  The level-1 routine with an exact truth on real data: the ArtiSynth tongue FE model (946 nodes, 740
  hexahedra, metres) is the atlas; the patient is the same mesh moved by a known smooth, invertible map
  (mesh.deform_known: a rotation, scaling and translation, plus four Gaussian bumps of 2 mm). Only the
  moved mesh's surface reaches the routine; its node error is measured against the moved mesh (issue
  target: mean <= 0.5 mm). `--set truth.seed=N` draws other bumps.
inputs:
  atlas_mesh: {type: mesh, default: ../../shared/data/mesh/tongue.node, options: {units: m},
               doc: "the tongue FE model, read in metres"}
nodes:
  truth: {type: mesh.deform_known, in: {mesh: atlas_mesh},
          params: {rotation_deg: [4, -3, 6], scaling: [1.06, 0.95, 1.03], translation_mm: [3, -2, 1.5],
                   bumps: 4, amplitude_mm: 2, width_mm: 20, seed: 1}}
  level1: {graph: synthetic_level1.yaml, in: {atlas_mesh: atlas_mesh, patient_surface: truth.surface, truth_mesh: truth.mesh}}
outputs:
  patient_surface:  {from: truth.surface, path: out/tongue/patient_surface.vtp}
  truth_mesh:       {from: truth.mesh, path: out/tongue/truth_mesh.vtu}
  patient_mesh:     {from: level1.patient_mesh, path: out/tongue/patient_mesh.vtu}
  patient_mesh_inp: {from: level1.patient_mesh_inp, path: out/tongue/patient_mesh.inp}
  patient_mesh_feb: {from: level1.patient_mesh_feb, path: out/tongue/patient_mesh.feb}
  atlas_jr:         level1.atlas_jr
  jr_before_repair: level1.jr_before_repair
  jr_after_repair:  level1.jr_after_repair
  node_error:       level1.node_error
  surface_error:    level1.surface_error
