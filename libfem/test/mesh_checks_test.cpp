// validate_mesh() on meshes built in memory.

#include "softgrasp/fem/mesh_checks.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(MeshValidate, FillsDefaultTagsAndBuildsTheLookup) {
  TetMesh mesh = testing::kuhn_cube(2);
  validate_mesh(mesh);
  ASSERT_EQ(mesh.node_tags.size(), 27U);
  EXPECT_EQ(mesh.node_tags.front(), 1);
  EXPECT_EQ(mesh.node_tags.back(), 27);
  EXPECT_EQ(mesh.tet_tags.back(), 48);
  EXPECT_EQ(mesh.nodes_by_tag.size(), 27U);
  for (Index i = 0; i < 27; ++i) EXPECT_EQ(mesh.node_index(i + 1), i);
}

TEST(MeshValidate, NodeIndexWorksWithUnsortedTagsAndWithoutLookup) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.node_tags = {80, 10, 70, 20, 60, 30, 50, 40};
  // Not validated yet: linear fallback.
  EXPECT_EQ(mesh.node_index(70), 2);
  EXPECT_FALSE(mesh.node_index(71).has_value());
  validate_mesh(mesh);
  EXPECT_EQ(mesh.nodes_by_tag, (std::vector<Index>{1, 3, 5, 7, 6, 4, 2, 0}));
  for (Index i = 0; i < 8; ++i) EXPECT_EQ(mesh.node_index(mesh.node_tags[static_cast<std::size_t>(i)]), i);
  EXPECT_FALSE(mesh.node_index(45).has_value());
  EXPECT_FALSE(mesh.node_index(5).has_value());
  EXPECT_FALSE(mesh.node_index(90).has_value());
}

TEST(MeshValidate, UniformNegativeOrientationIsFlipped) {
  TetMesh mesh = testing::kuhn_cube(2);
  for (auto& t : mesh.tets) std::swap(t[0], t[3]);
  validate_mesh(mesh);
  for (Index t = 0; t < mesh.num_tets(); ++t) EXPECT_GT(tet_signed_volume(mesh, t), 0.0);
}

TEST(MeshValidate, NegativeOrientationCanBeRefused) {
  TetMesh mesh = testing::kuhn_cube(1);
  for (auto& t : mesh.tets) std::swap(t[0], t[3]);
  mesh.source = "gen";
  MeshValidationOptions options;
  options.accept_uniform_negative_orientation = false;
  EXPECT_THAT([&] { validate_mesh(mesh, options); },
              ThrowsMessage<core::InputError>(HasSubstr("gen: element 1 is negatively oriented")));
}

TEST(MeshValidate, MixedOrientationNamesTheMinority) {
  TetMesh mesh = testing::kuhn_cube(2);
  for (auto& t : mesh.tets) std::swap(t[1], t[2]);  // all negative...
  std::swap(mesh.tets[7][1], mesh.tets[7][2]);      // ...but element 8
  std::swap(mesh.tets[30][1], mesh.tets[30][2]);    // and element 31
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(
                  HasSubstr("(in-memory mesh): element 8 is inverted: signed volume 0.167 m^3 "
                            "while 46 of the 48 tetrahedra have the opposite sign")));
  try {
    validate_mesh(mesh);
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("; 1 more: element 31"));
  }
}

TEST(MeshValidate, DegenerateToleranceIsRelativeToTheMeshSize) {
  // A 10 µm cube is as valid as a 1 m one.
  TetMesh tiny = testing::kuhn_cube(2, 5e-6);
  EXPECT_NO_THROW(validate_mesh(tiny));
  // A sliver: node moved to within 1e-14 of its opposite face.
  TetMesh mesh = testing::regular_tet(1.0);
  TetMesh flat = mesh;
  const Eigen::Vector3d a = mesh.nodes.col(0);
  const Eigen::Vector3d b = mesh.nodes.col(1);
  const Eigen::Vector3d c = mesh.nodes.col(2);
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d foot = mesh.nodes.col(3) - n * n.dot(mesh.nodes.col(3) - a);
  flat.nodes.col(3) = foot + 1e-14 * n;
  EXPECT_THAT([&] { validate_mesh(flat); },
              ThrowsMessage<core::InputError>(HasSubstr("element 1 is degenerate (flat)")));
  TetMesh thin = mesh;
  thin.nodes.col(3) = foot + 1e-6 * n;  // thin but real
  EXPECT_NO_THROW(validate_mesh(thin));
}

TEST(MeshValidate, SizeMismatchesAndBadIndices) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.node_tags = {1, 2, 3};
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("has 8 nodes but 3 node tags")));
  mesh = testing::kuhn_cube(1);
  mesh.tet_tags = {1};
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("has 6 tetrahedra but 1 element tags")));
  mesh = testing::kuhn_cube(1);
  mesh.tets[2][3] = 8;
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("element 3 references node index 8, outside 0..7")));
  mesh = testing::kuhn_cube(1);
  mesh.node_groups["top"] = {7, 3, 9};
  EXPECT_THAT(
      [&] { validate_mesh(mesh); },
      ThrowsMessage<core::InputError>(HasSubstr("node group 'top' holds node index 9, outside 0..7")));
  mesh = TetMesh{};
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("contains no tetrahedra")));
}

TEST(MeshValidate, GroupsAreSortedAndUnique) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.node_groups["g"] = {5, 1, 5, 3, 1};
  validate_mesh(mesh);
  EXPECT_EQ(mesh.node_groups.at("g"), (std::vector<Index>{1, 3, 5}));
}

TEST(MeshValidate, DuplicateTagsAndNonFiniteNodes) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.node_tags = {1, 2, 3, 4, 5, 6, 7, 3};
  EXPECT_THAT(
      [&] { validate_mesh(mesh); },
      ThrowsMessage<core::InputError>(HasSubstr("node 3: duplicate node tag 3; node 3 has the same tag")));
  mesh = testing::kuhn_cube(1);
  mesh.tet_tags = {9, 8, 7, 6, 5, 9};
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("duplicate element tag 9")));
  mesh = testing::kuhn_cube(1);
  mesh.nodes(1, 6) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { validate_mesh(mesh); },
              ThrowsMessage<core::InputError>(HasSubstr("node 7 has a non-finite coordinate")));
}

/// kuhn_cube(2) cut along x = 1: the cells with x > 1 get their own copies
/// of the nodes on that plane (tags 28, 29, ...), so the two halves touch
/// without sharing a node. Every other check passes.
TetMesh cracked_cube() {
  TetMesh mesh = testing::kuhn_cube(2);
  std::map<Index, Index> copy;
  for (auto& tet : mesh.tets) {
    double cx = 0.0;
    for (Index v : tet) cx += 0.25 * mesh.nodes(0, v);
    if (cx < 1.0) continue;
    for (Index& v : tet) {
      if (mesh.nodes(0, v) != 1.0) continue;
      auto [it, added] = copy.try_emplace(v, static_cast<Index>(mesh.nodes.cols()));
      if (added) {
        mesh.nodes.conservativeResize(3, mesh.nodes.cols() + 1);
        mesh.nodes.col(it->second) = mesh.nodes.col(v);
      }
      v = it->second;
    }
  }
  return mesh;
}

TEST(MeshValidate, CoincidentNodesOfACrackAreRefusedNamingBoth) {
  TetMesh mesh = cracked_cube();
  ASSERT_EQ(mesh.num_nodes(), 27 + 9);
  mesh.source = "crack.msh";
  try {
    validate_mesh(mesh);
    FAIL() << "a cracked mesh passed validate_mesh";
  } catch (const core::InputError& e) {
    // The lowest coincident pair: node 2 (0-based 1, at (1, 0, 0)) and its copy.
    EXPECT_THAT(e.what(), HasSubstr("crack.msh: node 28 is at the same position as node 2 (1, 0, 0)"));
    EXPECT_THAT(e.what(), HasSubstr("coincident nodes"));
    EXPECT_THAT(e.what(), HasSubstr("8 more"));
  }
  // Nearly coincident (1e-12 of the mesh's size apart) is coincident too.
  mesh = cracked_cube();
  mesh.nodes(1, 27) += 1e-12;
  EXPECT_THAT([&] { validate_mesh(mesh); }, ThrowsMessage<core::InputError>(HasSubstr("coincident nodes")));
}

TEST(MeshValidate, SourceMapLinesAppearInMessages) {
  TetMesh mesh = testing::kuhn_cube(1);
  mesh.source = "box.msh";
  std::swap(mesh.tets[4][1], mesh.tets[4][2]);
  MeshSourceMap where;
  where.tet_lines = {100, 101, 102, 103, 104, 105};
  EXPECT_THAT([&] { validate_mesh(mesh, MeshValidationOptions{}, where); },
              ThrowsMessage<core::InputError>(HasSubstr("box.msh:104: element 5 is inverted")));
}

}  // namespace
}  // namespace softgrasp::fem
