// Flat irregular tissue sheet for softgrasp (the paper's Pha01 phantom,
// ~0.15 x 0.10 x 0.01 m). Units: m.
//
// The outline is a straight attachment edge along y = 0 (x from 0 to 0.15)
// closed by an irregular spline; the sheet is that outline extruded by t in z.
// The face extruded from the straight edge is the Physical Surface
// "fixed_edge" (the sheet is clamped along it).
//
//   gmsh tissue.geo -3 -format msh41 -nt 1 -setnumber lc 0.00653 -o tissue.msh   (2,267 tets)
SetFactory("OpenCASCADE");
DefineConstant[ lc = {0.00653, Name "lc"} ];
t = 0.01;

Point(1) = {0.000, 0.000, 0};
Point(2) = {0.150, 0.000, 0};
Point(3) = {0.146, 0.030, 0};
Point(4) = {0.128, 0.058, 0};
Point(5) = {0.112, 0.094, 0};
Point(6) = {0.080, 0.100, 0};
Point(7) = {0.058, 0.078, 0};
Point(8) = {0.030, 0.092, 0};
Point(9) = {0.006, 0.070, 0};
Point(10) = {0.012, 0.036, 0};
Line(1) = {1, 2};
Spline(2) = {2, 3, 4, 5, 6, 7, 8, 9, 10, 1};
Curve Loop(1) = {1, 2};
Plane Surface(1) = {1};
ext[] = Extrude {0, 0, t} { Surface{1}; };

eps = 1e-6;
fix() = Surface In BoundingBox {-1, -eps, -eps, 1, eps, t + eps};
bot() = Surface In BoundingBox {-1, -1, -eps, 1, 1, eps};
top() = Surface In BoundingBox {-1, -1, t - eps, 1, 1, t + eps};
all() = Boundary{ Volume{ext[1]}; };
Physical Volume("tissue") = {ext[1]};
Physical Surface("fixed_edge") = {fix()};
Physical Surface("bottom") = {bot()};
Physical Surface("top") = {top()};
Physical Surface("side") = {all()};
Physical Surface("side") -= {fix(), bot(), top()};

Mesh.MeshSizeMax = lc;
