# The planar calibration task (planar_calibration.yaml) with the real eMNS of the paper's Section III-A in place of
# the ideal field: the shipped three-coil system (docs/architecture.md, field/coils.hpp) below the plate, its axes
# meeting at p0. As in the paper, the currents are solved once per step for the desired field at p0 (eq. 4) and
# every magnet feels the real, non-uniform field of those currents, gradient force included. currents.csv records
# them; the summary reports the largest current and any step a 50 A limit cut short.
name: planar-calibration-coils
task: {anatomy: planar_calibration, target: p0}
emns: {type: coils, system: default, control: center, field: [0.02, 0, 0]}
instrument:
  preset: validation
  insertion: 0.06  # all three magnets inside the coils' workspace (a 200 mm cube about p0) from the start
  advancer: {max_force: 0.1}  # N: the advancer stalls rather than push a jammed catheter harder
# The calibration sequence of planar_calibration.yaml, started 40 mm further in: 3 s of insertion at 1 cm/s, then
# the two +-60 deg field sweeps of 8 s.
inputs: planar_calibration_coils_inputs.csv
