description: >
  folded text
mesh: box.msh
material:
  model: neohookean
  young_modulus: 5e3
  poisson_ratio: 0.49
fixed:
  box: [-1, -1, -1, 0.001, 1, 1]
candidates: {auto: 2, clearance: 0.04}
features:
  auto: 8
