// Boundary surface extraction.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/mesh_quality.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fem {
namespace {

using ::testing::HasSubstr;

Eigen::Vector3d centroid(const TetMesh& mesh, const std::array<Index, 3>& tri) {
  return (mesh.nodes.col(tri[0]) + mesh.nodes.col(tri[1]) + mesh.nodes.col(tri[2])) / 3.0;
}

TEST(SurfaceExtract, UnitCubeHasSixAxisAlignedFaces) {
  TetMesh mesh = testing::kuhn_cube(1);
  validate_mesh(mesh);
  const SurfaceMesh s = extract_surface(mesh);
  ASSERT_EQ(s.triangles.size(), 12U);
  EXPECT_EQ(s.nodes, (std::vector<Index>{0, 1, 2, 3, 4, 5, 6, 7}));
  ASSERT_EQ(s.triangle_normals.cols(), 12);
  ASSERT_EQ(s.triangle_areas.size(), 12);
  // Normals are ±e_x, ±e_y, ±e_z; each direction carries area 1, and the
  // triangles with normal ±e_i lie on the face x_i = 1 or 0.
  std::map<std::pair<int, int>, double> area_by_direction;
  for (Eigen::Index t = 0; t < 12; ++t) {
    const Eigen::Vector3d n = s.triangle_normals.col(t);
    Eigen::Index axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(n(axis)), 1.0, 1e-15);
    EXPECT_NEAR(n.norm(), 1.0, 1e-15);
    const int sign = n(axis) > 0 ? 1 : -1;
    area_by_direction[{static_cast<int>(axis), sign}] += s.triangle_areas(t);
    const Eigen::Vector3d c = centroid(mesh, s.triangles[static_cast<std::size_t>(t)]);
    EXPECT_DOUBLE_EQ(c(axis), sign > 0 ? 1.0 : 0.0);
    // Orientation convention: (b − a) × (c − a) is the stored normal.
    const auto& tri = s.triangles[static_cast<std::size_t>(t)];
    const Eigen::Vector3d cross = (mesh.nodes.col(tri[1]) - mesh.nodes.col(tri[0]))
                                      .cross(mesh.nodes.col(tri[2]) - mesh.nodes.col(tri[0]));
    EXPECT_NEAR((cross.normalized() - n).norm(), 0.0, 1e-15);
  }
  ASSERT_EQ(area_by_direction.size(), 6U);
  for (const auto& [direction, area] : area_by_direction) EXPECT_NEAR(area, 1.0, 1e-15);
  EXPECT_NEAR(surface_area(s), 6.0, 1e-14);
  EXPECT_EQ(surface_euler_characteristic(s), 2);
  // Corner normals point out along the diagonal-ish directions.
  const Eigen::Vector3d center(0.5, 0.5, 0.5);
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const Eigen::Vector3d out = mesh.nodes.col(s.nodes[i]) - center;
    EXPECT_GT(s.node_normals.col(static_cast<Eigen::Index>(i)).dot(out), 0.0);
    EXPECT_NEAR(s.node_normals.col(static_cast<Eigen::Index>(i)).norm(), 1.0, 1e-14);
  }
}

TEST(SurfaceExtract, RefinedCubeSurfaceCountsAndOrientation) {
  TetMesh mesh = testing::kuhn_cube(3, 0.5);
  validate_mesh(mesh);
  const SurfaceMesh s = extract_surface(mesh);
  EXPECT_EQ(s.triangles.size(), 6U * 9U * 2U);
  EXPECT_EQ(s.nodes.size(), 64U - 8U);  // all but the 2x2x2 interior nodes
  EXPECT_TRUE(std::is_sorted(s.nodes.begin(), s.nodes.end()));
  EXPECT_EQ(surface_euler_characteristic(s), 2);
  EXPECT_NEAR(surface_area(s), 6.0 * 1.5 * 1.5, 1e-12);
  const Eigen::Vector3d center(0.75, 0.75, 0.75);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const Eigen::Vector3d n = s.triangle_normals.col(static_cast<Eigen::Index>(t));
    EXPECT_GT(n.dot(centroid(mesh, s.triangles[t]) - center), 0.0) << "triangle " << t << " points inward";
  }
  // Interior nodes are not surface nodes.
  for (Index v : s.nodes) {
    const Eigen::Vector3d x = mesh.nodes.col(v);
    const bool on_boundary = (x.array() == 0.0).any() || (x.array() == 1.5).any();
    EXPECT_TRUE(on_boundary) << "node " << v;
  }
}

TEST(SurfaceExtract, GmshSphereIsClosedAndOutward) {
  const TetMesh mesh = read_mesh(testing::data_path("sphere_msh41.msh"));
  const SurfaceMesh s = extract_surface(mesh);
  EXPECT_EQ(surface_euler_characteristic(s), 2);
  EXPECT_EQ(s.nodes.size() - s.triangles.size() / 2, 2U);  // closed triangulated sphere: V = F/2 + 2
  constexpr double r = 0.05;
  for (Index v : s.nodes) EXPECT_NEAR(mesh.nodes.col(v).norm(), r, 1e-9);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    EXPECT_GT(s.triangle_normals.col(static_cast<Eigen::Index>(t)).dot(centroid(mesh, s.triangles[t])), 0.0);
  }
  // The inscribed polyhedron's area is a bit below the sphere's.
  const double sphere = 4.0 * std::numbers::pi * r * r;
  EXPECT_LT(surface_area(s), sphere);
  EXPECT_GT(surface_area(s), 0.9 * sphere);
  // Divergence theorem: sum over triangles of A (n · centroid) = 3 V, exact
  // for flat triangles, so it checks every triangle's orientation and area.
  double flux = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto i = static_cast<Eigen::Index>(t);
    flux += s.triangle_areas(i) * s.triangle_normals.col(i).dot(centroid(mesh, s.triangles[t]));
  }
  EXPECT_NEAR(flux, 3.0 * compute_quality(mesh).volume, 1e-15);
  // Node normals are close to radial on a sphere.
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const Eigen::Vector3d radial = mesh.nodes.col(s.nodes[i]).normalized();
    EXPECT_GT(s.node_normals.col(static_cast<Eigen::Index>(i)).dot(radial), 0.95);
  }
}

TEST(SurfaceExtract, NonManifoldMeshThrows) {
  // Not validated: two tetrahedra touching along an edge.
  TetMesh mesh;
  mesh.source = "edge.msh";
  mesh.nodes.resize(3, 6);
  mesh.nodes << 0, 1, 0, 0, 0, 0,  //
      0, 0, 1, 0, -1, 0,           //
      0, 0, 0, 1, 0, -1;
  mesh.tets = {{0, 1, 2, 3}, {0, 1, 4, 5}};
  mesh.node_tags = {1, 2, 3, 4, 5, 6};
  EXPECT_THAT([&] { static_cast<void>(extract_surface(mesh)); },
              ::testing::ThrowsMessage<core::InputError>(
                  HasSubstr("edge.msh: non-manifold surface: the boundary edge between node 1 and node 2")));
}

TEST(SurfaceExtract, OutOfRangeNodeIndexThrowsInsteadOfCrashing) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.tets[3][1] = 42;
  EXPECT_THAT([&] { static_cast<void>(extract_surface(mesh)); },
              ::testing::ThrowsMessage<core::InputError>(
                  HasSubstr("element 4 references node index 42, outside 0..7")));
}

}  // namespace
}  // namespace softgrasp::fem
