# The paper's validation instrument tip (Table I: 110 mm distal, OD 1.0 mm, ID 0.8 mm, E 40 MPa / 600 MPa,
# three ring magnets) in free space, clamped 100 mm behind the distal section, under an ideal 20 mT field that
# turns in the x-y plane (inputs below).
name: free-rotating-field
time_step: 0.02
gravity: [0, 0, 0]
emns:
  type: uniform
  field: [0.02, 0.0, 0.0]
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  damping: {rayleigh_stiffness: 0.01, rayleigh_mass: 0.0}
  segments:
    - {length: 0.10, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, poisson_ratio: 0.45, density: 1100, node_density: 115}
    - {length: 0.11, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, poisson_ratio: 0.45, density: 1100, elements: 7}
  magnets:
    - {at: 0.0,   length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.035, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.07,  length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
inputs: free_rotating_field_inputs.csv
