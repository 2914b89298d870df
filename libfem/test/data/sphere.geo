// Test fixture for libfem's Gmsh readers: a sphere of radius 5 cm (built-in
// kernel, 8 octant patches), with physical groups. Regenerate with gmsh 4.8:
//   gmsh -3 sphere.geo -format msh41 -o sphere_msh41.msh
//   gmsh -3 sphere.geo -format msh22 -o sphere_msh22.msh
//   gmsh -3 sphere.geo -setnumber physical_groups 0 -format msh41 -o sphere_nophys_msh41.msh
// Without physical groups, gmsh saves every element, including a node for
// the arcs' centre point 1, which lies in no tetrahedron (the readers drop it).
DefineConstant[ physical_groups = 1 ];
r = 0.05;
lc = 0.025;
Point(1) = {0, 0, 0, lc};
Point(2) = {r, 0, 0, lc};
Point(3) = {0, r, 0, lc};
Point(4) = {0, 0, r, lc};
Point(5) = {-r, 0, 0, lc};
Point(6) = {0, -r, 0, lc};
Point(7) = {0, 0, -r, lc};
Circle(1) = {2, 1, 3};
Circle(2) = {3, 1, 5};
Circle(3) = {5, 1, 6};
Circle(4) = {6, 1, 2};
Circle(5) = {2, 1, 7};
Circle(6) = {7, 1, 5};
Circle(7) = {5, 1, 4};
Circle(8) = {4, 1, 2};
Circle(9) = {6, 1, 7};
Circle(10) = {7, 1, 3};
Circle(11) = {3, 1, 4};
Circle(12) = {4, 1, 6};
Curve Loop(1) = {1, 11, 8};
Curve Loop(2) = {2, 7, -11};
Curve Loop(3) = {3, -12, -7};
Curve Loop(4) = {4, -8, 12};
Curve Loop(5) = {5, 10, -1};
Curve Loop(6) = {-2, -10, 6};
Curve Loop(7) = {-3, -6, -9};
Curve Loop(8) = {-4, 9, -5};
For s In {1:8}
  Surface(s) = {s};
EndFor
Surface Loop(1) = {1:8};
Volume(1) = {1};
If (physical_groups)
  Physical Point("north") = {4};
  Physical Surface("upper") = {1, 2, 3, 4};
  Physical Surface("lower") = {5, 6, 7, 8};
  Physical Volume("body") = {1};
EndIf
