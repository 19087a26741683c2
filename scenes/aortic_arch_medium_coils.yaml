# The aortic-arch navigation (aortic_arch_medium.yaml) under the real eMNS: the shipped three-coil system, turned
# so that its coils lie behind the patient's back (the eMNS's vertical along the anatomy's y, its x along the body
# axis) and its 200 mm workspace holds the thoracic aorta, the arch and its branches. With `control: magnet` the
# currents are solved each step for the desired field at the distal magnet, as the reference code does, so the
# tip feels the commanded field wherever it is in the workspace; the other magnet and the gradient force feel the
# real, non-uniform field of those currents. The catheter enters at the thoracic aorta (80 mm below the arch's
# base), inside the workspace from the start. currents.csv records the currents of every step.
name: aortic-arch-medium-coils
task: {anatomy: aortic_arch, target: BCA}
# The probes query the lumen's signed distance, sampled when the arch is generated, instead of its mesh.
contact: {walls: distance_field}
emns:
  type: coils
  system: default
  control: magnet
  pose: {position: [0.025, -0.02, 0.01], orientation: [0.5, -0.5, 0.5, 0.5]}
  field: [0, 0, 0.02]
instrument:
  preset: aa_medium
  base: {position: [0.0437012693, -0.0331124003, -0.0800900193], orientation: [0.0, -0.70199643, 0.00218077, 0.71217713]}
  insertion: 0.03
  advancer: {max_force: 0.5}  # N: the advancer stalls rather than push a jammed catheter harder
# The inputs were recorded by the path-following operator, leading the field ahead of the tip (the gradient force
# pulls the magnets towards the coils): mcrsim run THIS.yaml --autopilot --autopilot-lead 1 --duration 20
inputs: aortic_arch_medium_coils_inputs.csv
