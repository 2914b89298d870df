# Cantilever beam for validation: 0.1 x 0.01 x 0.01 m, 40 x 4 x 4 cells x 6
# tetrahedra (3,840), clamped at x = 0 ("fixed_end"), loaded at x = 0.1
# ("free_end"). beam_coarse.msh and beam_fine.msh are the same beam at
# 20 x 2 x 2 and 60 x 6 x 6 cells, for refinement studies.
name: beam
description: >
  Cantilever 0.1 x 0.01 x 0.01 m, 3,840 tetrahedra, clamped at x = 0.
mesh: beam.msh
material:
  model: linear
  young_modulus: 100.0e3
  poisson_ratio: 0.3
  density: 1000.0
fixed:
  physical_group: fixed_end
candidates:
  auto: 20
features:
  auto: 75
