// Liver-like organ for softgrasp (the paper's Pha02 phantom, ~0.20 x 0.15 x 0.08 m).
// Axes: x left-right (long axis), y front-back, z up. Units: m.
//
// A large right lobe, a thinner left lobe turned slightly about z, and a small
// caudate lobe at the back-bottom, fused by a Boolean union (OpenCASCADE). The
// bottom of the right lobe is cut flat at z = zcut: that flat patch is where
// the phantom is glued to its support, the Physical Surface "fixed".
//
// One geometry, several mesh sizes (scripts/make-meshes.sh):
//   gmsh liver.geo -3 -format msh41 -nt 1 -setnumber lc 0.017  -o liver.msh         (1,330 tets)
//   gmsh liver.geo -3 -format msh41 -nt 1 -setnumber lc 0.022  -o liver_coarse.msh  (  750 tets)
//   gmsh liver.geo -3 -format msh41 -nt 1 -setnumber lc 0.0063 -o liver_fine.msh    (19,595 tets)
// The lobe intersections are deliberately transversal: near-tangent
// ellipsoids give sliver surface patches and 1-degree tetrahedra.
SetFactory("OpenCASCADE");
DefineConstant[ lc = {0.017, Name "lc"} ];
zcut = -0.032;

// Right lobe.
Sphere(1) = {0.045, 0.0, 0.005, 1.0};
Dilate {{0.045, 0.0, 0.005}, {0.060, 0.075, 0.043}} { Volume{1}; }
// Left lobe: thinner, forward, turned by 0.25 rad about z.
Sphere(2) = {-0.040, 0.010, 0.010, 1.0};
Dilate {{-0.040, 0.010, 0.010}, {0.055, 0.045, 0.020}} { Volume{2}; }
Rotate {{0, 0, 1}, {-0.040, 0.010, 0.010}, 0.25} { Volume{2}; }
// Caudate lobe, back-bottom.
Sphere(3) = {0.012, 0.045, -0.010, 1.0};
Dilate {{0.012, 0.045, -0.010}, {0.028, 0.022, 0.018}} { Volume{3}; }

BooleanUnion(10) = { Volume{1}; Delete; }{ Volume{2, 3}; Delete; };
Box(20) = {-0.2, -0.2, zcut - 0.1, 0.4, 0.4, 0.1};
BooleanDifference(30) = { Volume{10}; Delete; }{ Volume{20}; Delete; };

eps = 1e-5;
base() = Surface In BoundingBox {-1, -1, zcut - eps, 1, 1, zcut + eps};
all() = Boundary{ Volume{30}; };
Physical Volume("liver") = {30};
Physical Surface("fixed") = {base()};
Physical Surface("free_surface") = {all()};
Physical Surface("free_surface") -= {base()};

Mesh.MeshSizeMax = lc;
