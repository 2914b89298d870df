// Cantilever beam for validation: L x b x h = 0.1 x 0.01 x 0.01 m, clamped at
// x = 0 (Physical Surface "fixed_end"), loaded at x = L ("free_end").
// Structured: nx x ny x ny hexahedral cells (transfinite), each split into 6
// tetrahedra by gmsh, so refinement studies are clean (h halves exactly).
//
//   gmsh beam.geo -3 -format msh41 -nt 1 -setnumber nx 20 -setnumber ny 2 -o beam_coarse.msh  (  480 tets)
//   gmsh beam.geo -3 -format msh41 -nt 1 -setnumber nx 40 -setnumber ny 4 -o beam.msh         (3,840 tets)
//   gmsh beam.geo -3 -format msh41 -nt 1 -setnumber nx 60 -setnumber ny 6 -o beam_fine.msh    (12,960 tets)
SetFactory("OpenCASCADE");
DefineConstant[ nx = {40, Name "nx"}, ny = {4, Name "ny"} ];
L = 0.1; b = 0.01; h = 0.01;
Box(1) = {0, 0, 0, L, b, h};

eps = 1e-6;
// The four edges along x get nx cells, the eight edges of the end faces ny.
Transfinite Curve{ Curve In BoundingBox{-eps, -eps, -eps, L + eps, eps, eps} } = nx + 1;
Transfinite Curve{ Curve In BoundingBox{-eps, b - eps, -eps, L + eps, b + eps, eps} } = nx + 1;
Transfinite Curve{ Curve In BoundingBox{-eps, -eps, h - eps, L + eps, eps, h + eps} } = nx + 1;
Transfinite Curve{ Curve In BoundingBox{-eps, b - eps, h - eps, L + eps, b + eps, h + eps} } = nx + 1;
Transfinite Curve{ Curve In BoundingBox{-eps, -eps, -eps, eps, b + eps, h + eps} } = ny + 1;
Transfinite Curve{ Curve In BoundingBox{L - eps, -eps, -eps, L + eps, b + eps, h + eps} } = ny + 1;
Transfinite Surface{:};
Transfinite Volume{1};

fixed_end() = Surface In BoundingBox{-eps, -eps, -eps, eps, b + eps, h + eps};
free_end() = Surface In BoundingBox{L - eps, -eps, -eps, L + eps, b + eps, h + eps};
Physical Volume("beam") = {1};
Physical Surface("fixed_end") = {fixed_end()};
Physical Surface("free_end") = {free_end()};
Physical Surface("sides") = {Boundary{ Volume{1}; }};
Physical Surface("sides") -= {fixed_end(), free_end()};
