// TetGen .node/.ele reading.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "mesh_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/mesh_quality.hpp"

namespace softgrasp::fem {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

// Writes a Kuhn cube as TetGen files: indices from `base`, tetrahedra in
// TetGen's (negative) orientation unless `positive`.
void write_cube(const TempDir& dir, const std::string& stem, int base, bool positive, bool extras) {
  const TetMesh cube = testing::kuhn_cube(2, 0.01);
  std::string node =
      fmt::format("# Kuhn cube\n{} 3 {} {}\n", cube.num_nodes(), extras ? 1 : 0, extras ? 1 : 0);
  for (Index i = 0; i < cube.num_nodes(); ++i) {
    node += fmt::format("{}  {} {} {}", i + base, cube.nodes(0, i), cube.nodes(1, i), cube.nodes(2, i));
    if (extras) {
      const bool on_bottom = cube.nodes(2, i) == 0.0;
      node += fmt::format("  0.5  {}", on_bottom ? 3 : 0);
    }
    node += "\n";
  }
  std::string ele = fmt::format("{} 4 {}\n", cube.num_tets(), extras ? 1 : 0);
  for (Index t = 0; t < cube.num_tets(); ++t) {
    auto tet = cube.tets[static_cast<std::size_t>(t)];
    if (!positive) std::swap(tet[0], tet[1]);
    ele +=
        fmt::format("{} {} {} {} {}", t + base, tet[0] + base, tet[1] + base, tet[2] + base, tet[3] + base);
    if (extras) ele += fmt::format(" {}", t < 24 ? 1 : 2);  // region attribute
    ele += "   # tet\n";
  }
  static_cast<void>(dir.write(stem + ".node", node));
  static_cast<void>(dir.write(stem + ".ele", ele));
}

TEST(MeshTetgen, OneBasedNegativeConventionIsReoriented) {
  TempDir dir;
  write_cube(dir, "cube", 1, /*positive=*/false, /*extras=*/false);
  const TetMesh mesh = read_tetgen(dir.path() / "cube.node");
  EXPECT_EQ(mesh.num_nodes(), 27);
  EXPECT_EQ(mesh.num_tets(), 48);
  EXPECT_EQ(mesh.node_tags.front(), 1);
  EXPECT_EQ(mesh.tet_tags.back(), 48);
  EXPECT_EQ(mesh.source, (dir.path() / "cube.ele").string());
  for (Index t = 0; t < mesh.num_tets(); ++t) EXPECT_GT(tet_signed_volume(mesh, t), 0.0);
  EXPECT_NEAR(compute_quality(mesh).volume, 8e-6, 1e-18);
  EXPECT_TRUE(mesh.node_groups.empty());
}

TEST(MeshTetgen, ZeroBasedWithAttributesMarkersAndComments) {
  TempDir dir;
  write_cube(dir, "cube", 0, /*positive=*/false, /*extras=*/true);
  const TetMesh mesh = read_tetgen(dir.path() / "cube.ele");
  EXPECT_EQ(mesh.node_tags.front(), 0);
  ASSERT_TRUE(mesh.node_index(0).has_value());
  EXPECT_EQ(*mesh.node_index(0), 0);
  ASSERT_TRUE(mesh.node_groups.contains("boundary_marker_3"));
  const auto& bottom = mesh.node_groups.at("boundary_marker_3");
  EXPECT_EQ(bottom.size(), 9U);
  for (Index v : bottom) EXPECT_EQ(mesh.nodes(2, v), 0.0);
  ASSERT_TRUE(mesh.node_groups.contains("region_1"));
  ASSERT_TRUE(mesh.node_groups.contains("region_2"));
  EXPECT_EQ(mesh.node_groups.size(), 3U);
  for (Index t = 0; t < mesh.num_tets(); ++t) EXPECT_GT(tet_signed_volume(mesh, t), 0.0);
}

TEST(MeshTetgen, PositiveFileIsKeptAndBothPathsReadTheSame) {
  TempDir dir;
  write_cube(dir, "cube", 1, /*positive=*/true, /*extras=*/false);
  const TetMesh a = read_mesh(dir.path() / "cube.node");
  const TetMesh b = read_mesh(dir.path() / "cube.ele");
  const TetMesh cube = testing::kuhn_cube(2, 0.01);
  EXPECT_EQ(a.tets, cube.tets);  // not reordered
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.node_tags, b.node_tags);
}

TEST(MeshTetgen, MixedOrientationNamesTheInvertedElement) {
  TempDir dir;
  write_cube(dir, "cube", 1, /*positive=*/false, /*extras=*/false);
  // Flip tetrahedron 5 (line 6 of the .ele: the header is line 1) back.
  std::string ele = testing::read_file(dir.path() / "cube.ele");
  std::size_t at = 0;
  for (int line = 1; line < 6; ++line) at = ele.find('\n', at) + 1;
  const std::size_t end = ele.find('\n', at);
  const TetMesh cube = testing::kuhn_cube(2, 0.01);
  const auto& t = cube.tets[4];
  ele.replace(at, end - at, fmt::format("5 {} {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1));
  static_cast<void>(dir.write("cube.ele", ele));
  EXPECT_THAT([&] { static_cast<void>(read_tetgen(dir.path() / "cube.ele")); },
              ::testing::ThrowsMessage<core::InputError>(HasSubstr("cube.ele:6: element 5 is inverted")));
}

}  // namespace
}  // namespace softgrasp::fem
