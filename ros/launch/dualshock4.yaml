# The gamepad mapping of `mcrsim ros` (private parameters ~joy/*), for a DualShock 4 on the Linux hid-sony
# driver as joy_node reports it: axes 0/1 the left stick (left +1, forward +1), 2 L2 and 5 R2 (+1 released,
# -1 fully pressed). The left stick points the field (field_magnitude, T) in the plane of up_direction (stick
# forward) and left_direction (stick left), world frame; released, the field keeps its direction. R2 inserts and
# L2 retracts, at max_speed (m/s) fully pressed. The field grid of the markers lies in the same plane.
joy:
  field_axis_up: 1
  field_axis_left: 0
  insert_axis: 5
  retract_axis: 2
  up_direction: [1.0, 0.0, 0.0]
  left_direction: [0.0, 1.0, 0.0]
  field_magnitude: 0.02
  max_speed: 0.01
  deadzone: 0.3
field_grid:
  size: 0.1
  points: 9
  arrow_scale: 1.0
