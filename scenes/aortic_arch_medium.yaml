# Aortic-arch navigation (paper Section IV-A, Fig. 6a): a magnetic angiography catheter with the medium
# distal section of Table I is pushed up the descending aorta from the femoral side, over the arch, and its
# tip is steered into the brachiocephalic artery (BCA). Generated type I arch (docs/anatomy.md), ideal
# uniform field at the eMNS centre, the paper's numerics (6 distal nodes, 0.6 nodes/cm, dt 20 ms, mu 0.02).
name: aortic-arch-medium
task: {anatomy: aortic_arch, target: BCA}
# The probes query the lumen's signed distance, sampled when the arch is generated, instead of its mesh.
contact: {walls: distance_field}
emns: {type: uniform, field: [0, 0, 0.02]}
instrument:
  preset: aa_medium
  insertion: 0.03
  advancer: {max_force: 0.5}  # N: the advancer stalls rather than push a jammed catheter harder
# The inputs were recorded by the path-following operator: mcrsim run THIS.yaml --autopilot --duration 20
inputs: aortic_arch_medium_inputs.csv
