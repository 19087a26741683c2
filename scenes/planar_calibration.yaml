# Planar phantom, obstacle-free (paper Section III-C, Fig. 5 "Calibration"): the validation m-CR of Table I is
# inserted until its tip reaches the workspace centre p0, then the in-plane field swings +-60 deg twice and
# returns along the insertion axis. Generated phantom (docs/anatomy.md), ideal uniform field, the paper's
# numerics (7 distal nodes, 1.15 nodes/cm, dt 20 ms, mu 0.01). The task: the tip ends within 10 mm of p0.
name: planar-calibration
task: {anatomy: planar_calibration, target: p0}
emns: {type: uniform, field: [0.02, 0, 0]}
instrument:
  preset: validation
  insertion: 0.02
  advancer: {max_force: 0.1}  # N: the advancer stalls rather than push a jammed catheter harder
# The inputs were written by hand: 7 s of insertion at 1 cm/s, then two +-60 deg field sweeps of 8 s.
inputs: planar_calibration_inputs.csv
