// Gmsh MSH 2.2 / 4.1 reading: real gmsh output and hand-written files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/mesh_quality.hpp"

namespace softgrasp::fem {
namespace {

using testing::data_path;
using ::testing::HasSubstr;
using testing::TempDir;

constexpr double kRadius = 0.05;  // sphere.geo

void expect_same_mesh(const TetMesh& a, const TetMesh& b) {
  ASSERT_EQ(a.num_nodes(), b.num_nodes());
  ASSERT_EQ(a.num_tets(), b.num_tets());
  EXPECT_EQ(a.node_tags, b.node_tags);
  EXPECT_EQ(a.tet_tags, b.tet_tags);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ((a.nodes - b.nodes).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.node_groups, b.node_groups);
}

TEST(MeshGmsh, SphereMsh41LoadsWithGroups) {
  const TetMesh mesh = read_gmsh(data_path("sphere_msh41.msh"));
  EXPECT_EQ(mesh.num_nodes(), 132);
  EXPECT_GT(mesh.num_tets(), 200);
  EXPECT_EQ(mesh.source, data_path("sphere_msh41.msh").string());
  ASSERT_EQ(mesh.node_groups.size(), 4U);
  ASSERT_TRUE(mesh.node_groups.contains("body"));
  EXPECT_EQ(mesh.node_groups.at("body").size(), 132U);
  const auto& north = mesh.node_groups.at("north");
  ASSERT_EQ(north.size(), 1U);
  EXPECT_NEAR((mesh.nodes.col(north[0]) - Eigen::Vector3d(0, 0, kRadius)).norm(), 0.0, 1e-15);
  for (Index v : mesh.node_groups.at("upper")) {
    EXPECT_GE(mesh.nodes(2, v), -1e-12);
    EXPECT_NEAR(mesh.nodes.col(v).norm(), kRadius, 1e-9);
  }
  for (Index v : mesh.node_groups.at("lower")) EXPECT_LE(mesh.nodes(2, v), 1e-12);
  // Every tetrahedron positive; the inscribed polyhedron is a bit smaller
  // than the sphere.
  const MeshQuality q = compute_quality(mesh);
  EXPECT_GT(q.min_tet_volume, 0.0);
  const double sphere = 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  EXPECT_LT(q.volume, sphere);
  EXPECT_GT(q.volume, 0.8 * sphere);
}

TEST(MeshGmsh, Msh22AndMsh41GiveIdenticalMeshes) {
  const TetMesh a = read_gmsh(data_path("sphere_msh41.msh"));
  const TetMesh b = read_gmsh(data_path("sphere_msh22.msh"));
  expect_same_mesh(a, b);
}

TEST(MeshGmsh, ReadMeshDispatchesOnExtension) {
  const TetMesh a = read_mesh(data_path("sphere_msh41.msh"));
  EXPECT_EQ(a.num_nodes(), 132);
  TempDir dir;
  const auto upper = dir.write("SPHERE.MSH", testing::read_file(data_path("sphere_msh22.msh")));
  EXPECT_EQ(read_mesh(upper).num_tets(), a.num_tets());
}

// gmsh 4.8 without physical groups saves the arcs' centre point (node 1 at
// the origin, a type-15 point element of no group) although no tetrahedron
// uses it; the reader drops it and keeps the same tetrahedra.
TEST(MeshGmsh, GeometryPointOutsideTheTetsIsDroppedWhenInNoGroup) {
  const std::string text = testing::read_file(data_path("sphere_nophys_msh41.msh"));
  ASSERT_THAT(text, HasSubstr("$Nodes\n28 133 1 133\n0 1 0 1\n1\n0 0 0\n"));  // the file does hold it
  const TetMesh mesh = read_gmsh(data_path("sphere_nophys_msh41.msh"));
  const TetMesh with_groups = read_gmsh(data_path("sphere_msh41.msh"));
  EXPECT_EQ(mesh.num_nodes(), 132);
  EXPECT_EQ(mesh.num_tets(), with_groups.num_tets());
  EXPECT_FALSE(mesh.node_index(1).has_value());
  EXPECT_TRUE(mesh.node_groups.empty());
  // The same node positions as the mesh with groups (which gmsh wrote
  // without the centre point).
  const auto sorted_points = [](const TetMesh& m) {
    std::vector<std::array<double, 3>> p;
    for (Index i = 0; i < m.num_nodes(); ++i) p.push_back({m.nodes(0, i), m.nodes(1, i), m.nodes(2, i)});
    std::sort(p.begin(), p.end());
    return p;
  };
  EXPECT_EQ(sorted_points(mesh), sorted_points(with_groups));
  EXPECT_NEAR(compute_quality(mesh).volume, compute_quality(with_groups).volume, 1e-12);
}

TEST(MeshGmsh, NodeIndexFindsEveryTag) {
  const TetMesh mesh = read_gmsh(data_path("sphere_msh41.msh"));
  ASSERT_EQ(mesh.nodes_by_tag.size(), mesh.node_tags.size());
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    const auto found = mesh.node_index(mesh.node_tags[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(*found, i);
  }
  EXPECT_FALSE(mesh.node_index(0).has_value());
  EXPECT_FALSE(mesh.node_index(100000).has_value());
  EXPECT_FALSE(mesh.node_index(-3).has_value());
}

TEST(MeshGmsh, HandWrittenMsh41) {
  TempDir dir;
  const TetMesh mesh = read_gmsh(dir.write("two.msh", testing::kTwoTetsMsh41));
  EXPECT_EQ(mesh.num_nodes(), 5);
  EXPECT_EQ(mesh.num_tets(), 2);
  EXPECT_EQ(mesh.tet_tags, (std::vector<Tag>{20, 21}));
  EXPECT_EQ(mesh.node_tags, (std::vector<Tag>{1, 2, 3, 4, 5}));
  EXPECT_EQ(mesh.nodes.col(1), Eigen::Vector3d(1, 0, 0));  // parametric u, v ignored
  EXPECT_EQ(mesh.nodes.col(4), Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(mesh.node_groups.at("bottom face"), (std::vector<Index>{0, 1, 2}));
  EXPECT_EQ(mesh.node_groups.at("tissue"), (std::vector<Index>{0, 1, 2, 3, 4}));
  EXPECT_EQ(mesh.node_groups.at("7"), (std::vector<Index>{0}));  // unnamed group: its number
  EXPECT_EQ(mesh.node_groups.size(), 3U);
  for (Index t = 0; t < mesh.num_tets(); ++t)
    EXPECT_NEAR(tet_signed_volume(mesh, t), 1.0 / 6.0 * (t == 0 ? 1 : 2), 1e-15);
}

TEST(MeshGmsh, HandWrittenMsh22EqualsMsh41) {
  TempDir dir;
  const TetMesh a = read_gmsh(dir.write("a.msh", testing::kTwoTetsMsh41));
  const TetMesh b = read_gmsh(dir.write("b.msh", testing::kTwoTetsMsh22));
  expect_same_mesh(a, b);
}

TEST(MeshGmsh, WindowsLineEndingsAndBlankLinesAreAccepted) {
  TempDir dir;
  std::string crlf;
  for (char c : std::string(testing::kTwoTetsMsh22)) {
    if (c == '\n')
      crlf += "\r\n";
    else
      crlf += c;
  }
  crlf += "\r\n\r\n";
  const TetMesh mesh = read_gmsh(dir.write("crlf.msh", crlf));
  EXPECT_EQ(mesh.num_tets(), 2);
  EXPECT_EQ(mesh.node_groups.at("bottom face"), (std::vector<Index>{0, 1, 2}));
}

TEST(MeshGmsh, UniformlyNegativeFileIsReorientedToPositive) {
  // Both tetrahedra written with two nodes swapped.
  std::string text = testing::kTwoTetsMsh22;
  text.replace(text.find("20 4 2 6 1 1 2 3 4"), 18, "20 4 2 6 1 1 3 2 4");
  text.replace(text.find("21 4 2 6 1 2 3 4 5"), 18, "21 4 2 6 1 3 2 4 5");
  TempDir dir;
  const TetMesh mesh = read_gmsh(dir.write("neg.msh", text));
  for (Index t = 0; t < mesh.num_tets(); ++t) EXPECT_GT(tet_signed_volume(mesh, t), 0.0);
  EXPECT_EQ(mesh.tet_tags, (std::vector<Tag>{20, 21}));
}

// A point element in no physical group on a node of no tetrahedron: dropped
// (gmsh writes such geometry points); the same node in a physical group is
// an error; with no element at all it is an unreferenced node.
TEST(MeshGmsh, ExtraNodeOnlyInUngroupedPointElementIsDropped) {
  std::string text = testing::kTwoTetsMsh22;
  text.replace(text.find("5\n1 0 0 0\n"), 10, "6\n1 0 0 0\n");
  text.replace(text.find("5 1 1 1\n"), 8, "5 1 1 1\n9 7 7 7\n");
  text.replace(text.find("4\n10 15"), 7, "5\n12 15 0 9\n10 15");
  TempDir dir;
  const TetMesh mesh = read_gmsh(dir.write("extra.msh", text));
  EXPECT_EQ(mesh.num_nodes(), 5);
  EXPECT_FALSE(mesh.node_index(9).has_value());
}

TEST(MeshGmsh, ExtraNodeInPhysicalGroupIsAnError) {
  std::string text = testing::kTwoTetsMsh22;
  text.replace(text.find("5\n1 0 0 0\n"), 10, "6\n1 0 0 0\n");
  text.replace(text.find("5 1 1 1\n"), 8, "5 1 1 1\n9 7 7 7\n");
  text.replace(text.find("4\n10 15"), 7, "5\n12 15 2 7 3 9\n10 15");
  TempDir dir;
  const auto path = dir.write("grouped.msh", text);
  try {
    static_cast<void>(read_gmsh(path));
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":20: element 12 of physical group '7' uses node 9"));
    EXPECT_THAT(e.what(), HasSubstr("belongs to no tetrahedron"));
  }
}

TEST(MeshGmsh, StrayNodeInNoElementIsAnError) {
  std::string text = testing::kTwoTetsMsh22;
  text.replace(text.find("5\n1 0 0 0\n"), 10, "6\n1 0 0 0\n");
  text.replace(text.find("5 1 1 1\n"), 8, "5 1 1 1\n9 7 7 7\n");
  TempDir dir;
  const auto path = dir.write("stray.msh", text);
  try {
    static_cast<void>(read_gmsh(path));
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string() + ":16: node 9 is not referenced by any tetrahedron"));
  }
}

}  // namespace
}  // namespace softgrasp::fem
