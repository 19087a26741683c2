# Internal carotid artery exploration (paper Section IV-B, Fig. 6b): a magnetic guidewire with the medium
# distal section of Table I climbs the cervical ICA and the carotid siphon and its tip is steered into a giant
# intracranial aneurysm on the anterior genu. Generated ICA (docs/anatomy.md), ideal uniform field at the eMNS
# centre, the paper's numerics (10 distal nodes, 1.5 nodes/cm, dt 5 ms, mu 0.3).
name: ica-aneurysm-medium
task: {anatomy: ica_aneurysm, target: aneurysm}
emns: {type: uniform, field: [0, 0, 0.02]}
# The vessel is 4 mm wide: candidates within half a millimetre; the probes query the lumen's signed distance,
# sampled when the vessel is generated, instead of its mesh.
contact: {alarm_distance: 0.5e-3, walls: distance_field}
instrument:
  preset: ica_medium
  insertion: 0.01
  # A force-limited advancer (N): a push that would take the proximal force above 3 N stalls, and the careful
  # operator eases off (AutopilotSettings::ease_at). The medium tip's navigation needs up to 2.3 N at the neck.
  advancer: {max_force: 3.0}
# The inputs were recorded by the path-following operator:
#   mcrsim run THIS.yaml --autopilot --autopilot-speed 0.01 --duration 20
inputs: ica_aneurysm_medium_inputs.csv
