# Flat irregular tissue sheet, the paper's Pha01 size (2,267 tetrahedra;
# the paper's has 2,279), E = 100 kPa, clamped along its straight edge
# (Physical Surface "fixed_edge", y = 0).
name: tissue
description: >
  Irregular tissue sheet, 0.15 x 0.10 x 0.01 m, 2,267 tetrahedra; clamped
  along the straight edge y = 0.
mesh: tissue.msh
material:
  model: corotational
  young_modulus: 100.0e3
  poisson_ratio: 0.3
  density: 1000.0
fixed:
  physical_group: fixed_edge
candidates:
  # No grasp within 2 cm of the clamp: on the 1 cm sheet a grasp 3-7 mm
  # from it crushed the elements in between (config/scenes/README.md).
  auto: 20
  clearance: 0.02
features:
  auto: 75
