morphflow: 1
doc: >
  The built-in demo (`morphflow demo DIR`): the level-1 routine (synthetic_level1.yaml) on data that
  morphflow makes itself. The atlas is a hexahedral mesh of a bent, lobed blob (mesh.phantom); the patient
  is that mesh moved by a known smooth, invertible map (mesh.deform_known: a rotation, scaling and
  translation, plus four Gaussian bumps of 2 mm). The routine gets only the patient's surface; the moved
  mesh is the truth its node error is measured against.
nodes:
  atlas: {type: mesh.phantom}
  truth: {type: mesh.deform_known, in: {mesh: atlas.mesh},
          params: {rotation_deg: [4, -3, 6], scaling: [1.06, 0.95, 1.03], translation_mm: [3, -2, 1.5],
                   bumps: 4, amplitude_mm: 2, width_mm: 20, seed: 1}}
  level1: {graph: synthetic_level1.yaml, in: {atlas_mesh: atlas.mesh, patient_surface: truth.surface, truth_mesh: truth.mesh}}
outputs:
  atlas_mesh:       {from: atlas.mesh, path: inputs/atlas_mesh.vtu}
  patient_surface:  {from: truth.surface, path: inputs/patient_surface.vtp}
  truth_mesh:       {from: truth.mesh, path: inputs/truth_mesh.vtu}
  patient_mesh:     {from: level1.patient_mesh, path: outputs/patient_mesh.vtu}
  patient_mesh_inp: {from: level1.patient_mesh_inp, path: outputs/patient_mesh.inp}
  patient_mesh_feb: {from: level1.patient_mesh_feb, path: outputs/patient_mesh.feb}
  atlas_image:      {from: level1.atlas_image, path: outputs/atlas_image.mha}
  patient_image:    {from: level1.patient_image, path: outputs/patient_image.mha}
  warped_patient:   {from: level1.warped_patient, path: outputs/warped_patient_image.mha}
  atlas_jr:         level1.atlas_jr
  jr_before_repair: level1.jr_before_repair
  jr_after_repair:  level1.jr_after_repair
  node_error:       level1.node_error
  surface_error:    level1.surface_error
