# Planar phantom, freeform (paper Section III-C, Fig. 5): the validation m-CR of Table I is inserted into a 4 mm
# high, 200 mm square phantom centred on the eMNS workspace centre and steered to its target. Generated phantom
# (docs/anatomy.md), ideal uniform field in the plane, the paper's numerics (7 distal nodes, 1.15 nodes/cm,
# dt 20 ms, mu 0.01).
name: planar-freeform
task: {anatomy: planar_freeform, target: goal}
emns: {type: uniform, field: [0.02, 0, 0]}
instrument:
  preset: validation
  insertion: 0.02
  advancer: {max_force: 0.1}  # N: the advancer stalls rather than push a jammed catheter harder
# The inputs were recorded by the path-following operator:
#   mcrsim run THIS.yaml --autopilot --autopilot-speed 0.01 --duration 18
inputs: planar_freeform_inputs.csv
