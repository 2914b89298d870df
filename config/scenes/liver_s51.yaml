# The paper's FEM accuracy check (section 5.1): a coarse liver (750
# tetrahedra; the paper's has 778), E = 1000 MPa, nu = 0.3, linear, loaded
# with 100 N at one node and compared with a commercial solver (here
# CalculiX, libfem/test/calculix_reference.hpp).
name: liver_s51
description: >
  Coarse liver (750 tetrahedra) with the paper's section 5.1 material,
  E = 1000 MPa, nu = 0.3, linear elasticity.
mesh: liver_coarse.msh
material:
  model: linear
  young_modulus: 1000.0e6
  poisson_ratio: 0.3
  density: 1000.0
fixed:
  physical_group: fixed
candidates:
  auto: 20
features:
  auto: 75
