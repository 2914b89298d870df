# The liver of liver.yaml meshed finer (19,595 tetrahedra), for scaling
# benchmarks. Same geometry, material, fixed patch and point counts.
name: liver_fine
description: >
  Liver-like organ of liver.yaml at 19,595 tetrahedra (gmsh lc = 6.3 mm).
mesh: liver_fine.msh
material:
  model: corotational
  young_modulus: 100.0e3
  poisson_ratio: 0.3
  density: 1000.0
fixed:
  physical_group: fixed
candidates:
  auto: 20
features:
  auto: 75
