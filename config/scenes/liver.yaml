# Liver-like organ, the paper's Pha02 size (1,330 tetrahedra), E = 100 kPa.
# The right lobe's flat bottom patch (Physical Surface "fixed") is glued to
# the support. See README.md for every key.
name: liver
description: >
  Liver-like organ (right, left and caudate lobes), 0.20 x 0.15 x 0.08 m,
  1,330 tetrahedra; fixed on the flat bottom patch of the right lobe.
mesh: liver.msh
material:
  model: corotational
  young_modulus: 100.0e3   # Pa
  poisson_ratio: 0.3
  density: 1000.0          # kg/m^3
fixed:
  physical_group: fixed
candidates:
  auto: 20
features:
  auto: 75
