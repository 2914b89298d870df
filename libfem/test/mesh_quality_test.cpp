// Geometric quality figures.

#include "softgrasp/fem/mesh_quality.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh_test_support.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

TEST(Quality, RegularTetrahedron) {
  const double a = 0.02;
  TetMesh mesh = testing::regular_tet(a);
  validate_mesh(mesh);
  const MeshQuality q = compute_quality(mesh);
  const double volume = a * a * a / (6.0 * std::sqrt(2.0));
  EXPECT_NEAR(q.volume, volume, 1e-15 * volume);
  EXPECT_NEAR(q.min_tet_volume, volume, 1e-15 * volume);
  EXPECT_NEAR(q.max_tet_volume, volume, 1e-15 * volume);
  const double dihedral = std::acos(1.0 / 3.0) * kDeg;  // 70.5288°
  EXPECT_NEAR(q.min_dihedral_deg, dihedral, 1e-10);
  EXPECT_NEAR(q.max_dihedral_deg, dihedral, 1e-10);
  EXPECT_NEAR(q.max_aspect_ratio, 1.0, 1e-12);
  EXPECT_NEAR(q.mean_aspect_ratio, 1.0, 1e-12);
}

// Every Kuhn tetrahedron of a cube is the orthoscheme with vertices
// 000, 100, 110, 111 up to symmetry: dihedral angles 45° (twice), 60° and
// 90° (three times); R = √3/2 (the cube's circumsphere), r = 1/(2(1+√2)).
TEST(Quality, CubeOfKuhnTetrahedra) {
  for (int n : {1, 3}) {
    const double h = 0.01;
    TetMesh mesh = testing::kuhn_cube(n, h);
    validate_mesh(mesh);
    const MeshQuality q = compute_quality(mesh);
    const double side = n * h;
    EXPECT_NEAR(q.volume, side * side * side, 1e-13 * side * side * side) << n;
    EXPECT_NEAR(q.min_tet_volume, h * h * h / 6.0, 1e-12 * h * h * h) << n;
    EXPECT_NEAR(q.max_tet_volume, h * h * h / 6.0, 1e-12 * h * h * h) << n;
    EXPECT_NEAR(q.min_dihedral_deg, 45.0, 1e-10) << n;
    EXPECT_NEAR(q.max_dihedral_deg, 90.0, 1e-10) << n;
    const double ratio = (1.0 + std::sqrt(2.0)) / std::sqrt(3.0);
    EXPECT_NEAR(q.max_aspect_ratio, ratio, 1e-12) << n;
    EXPECT_NEAR(q.mean_aspect_ratio, ratio, 1e-12) << n;
  }
}

TEST(Quality, SliverHasSmallAnglesAndLargeAspect) {
  // Four nearly coplanar points at the corners of a square, lifted ±ε.
  const double eps = 1e-3;
  TetMesh mesh;
  mesh.nodes.resize(3, 4);
  mesh.nodes << 0, 1, 1, 0,  //
      0, 0, 1, 1,            //
      eps, -eps, eps, -eps;
  mesh.tets = {{0, 1, 2, 3}};
  validate_mesh(mesh);
  const MeshQuality q = compute_quality(mesh);
  EXPECT_LT(q.min_dihedral_deg, 1.0);
  EXPECT_GT(q.max_dihedral_deg, 179.0);
  EXPECT_GT(q.max_aspect_ratio, 100.0);
  EXPECT_GT(q.volume, 0.0);
}

TEST(Quality, ScaleInvariantFiguresOfTheGmshSphere) {
  TetMesh mesh = read_mesh(testing::data_path("sphere_msh41.msh"));
  const MeshQuality q = compute_quality(mesh);
  EXPECT_GT(q.min_dihedral_deg, 5.0);
  EXPECT_LT(q.max_dihedral_deg, 175.0);
  EXPECT_GE(q.mean_aspect_ratio, 1.0);
  EXPECT_GE(q.max_aspect_ratio, q.mean_aspect_ratio);
  EXPECT_LE(q.min_tet_volume, q.max_tet_volume);
  mesh.nodes *= 1000.0;  // m -> mm: angles and ratios unchanged, volume × 1e9
  const MeshQuality big = compute_quality(mesh);
  EXPECT_NEAR(big.volume, q.volume * 1e9, 1e-9 * big.volume);
  EXPECT_NEAR(big.min_dihedral_deg, q.min_dihedral_deg, 1e-9);
  EXPECT_NEAR(big.max_aspect_ratio, q.max_aspect_ratio, 1e-9 * q.max_aspect_ratio);
  EXPECT_NEAR(big.mean_aspect_ratio, q.mean_aspect_ratio, 1e-9 * q.mean_aspect_ratio);
}

TEST(Quality, EmptyMeshGivesZeros) {
  const MeshQuality q = compute_quality(TetMesh{});
  EXPECT_EQ(q.volume, 0.0);
  EXPECT_EQ(q.max_aspect_ratio, 0.0);
}

}  // namespace
}  // namespace softgrasp::fem
