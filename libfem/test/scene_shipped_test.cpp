// The shipped scenes (config/scenes/*.yaml) load and have the stated sizes.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/mesh_quality.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::fem {
namespace {

namespace fs = std::filesystem;
using test_support::scene_file;

struct Expected {
  std::string file;
  Index nodes;
  Index tets;
  std::size_t fixed;
  Eigen::Vector3d size;  // bounding box extents (m)
  double volume;         // m^3
  MaterialModel model;
  double young_modulus;
};

void expect_scene(const Expected& x) {
  SCOPED_TRACE(x.file);
  const Scene s = load_scene(scene_file(x.file));
  EXPECT_EQ(s.mesh.num_nodes(), x.nodes);
  EXPECT_EQ(s.mesh.num_tets(), x.tets);
  EXPECT_EQ(s.fixed_nodes.size(), x.fixed);
  const Eigen::Vector3d size = s.mesh.nodes.rowwise().maxCoeff() - s.mesh.nodes.rowwise().minCoeff();
  EXPECT_TRUE(size.isApprox(x.size, 5e-3)) << size.transpose();
  const MeshQuality q = compute_quality(s.mesh);
  EXPECT_NEAR(q.volume, x.volume, 1e-3 * x.volume);
  EXPECT_GT(q.min_dihedral_deg, 10.0) << "a shipped mesh should have no slivers";

  EXPECT_EQ(s.material.model, x.model);
  EXPECT_DOUBLE_EQ(s.material.young_modulus, x.young_modulus);
  EXPECT_DOUBLE_EQ(s.material.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(s.material.density, 1000.0);

  ASSERT_EQ(s.candidate_nodes.size(), 20u);
  ASSERT_EQ(s.feature_nodes.size(), 75u);
  const std::set<Index> surface(s.surface.nodes.begin(), s.surface.nodes.end());
  const std::set<Index> fixed(s.fixed_nodes.begin(), s.fixed_nodes.end());
  const std::set<Index> candidates(s.candidate_nodes.begin(), s.candidate_nodes.end());
  const std::set<Index> features(s.feature_nodes.begin(), s.feature_nodes.end());
  EXPECT_EQ(candidates.size(), 20u) << "candidates repeat";
  EXPECT_EQ(features.size(), 75u) << "features repeat";
  EXPECT_TRUE(std::is_sorted(s.fixed_nodes.begin(), s.fixed_nodes.end()));
  for (Index i : s.candidate_nodes) {
    EXPECT_TRUE(surface.contains(i)) << "candidate " << s.mesh.node_tags[i] << " not on the surface";
    EXPECT_FALSE(fixed.contains(i)) << "candidate " << s.mesh.node_tags[i] << " is fixed";
  }
  for (Index i : s.feature_nodes) {
    EXPECT_TRUE(surface.contains(i)) << "feature " << s.mesh.node_tags[i] << " not on the surface";
    EXPECT_FALSE(fixed.contains(i)) << "feature " << s.mesh.node_tags[i] << " is fixed";
    EXPECT_FALSE(candidates.contains(i)) << "automatic features avoid candidates";
  }

  // Evenly spread: no two candidates closer than a fifth of the mean spacing
  // of 20 points on a surface of this extent.
  const double typical = size.norm() / std::sqrt(20.0);
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < s.candidate_nodes.size(); ++a) {
    for (std::size_t b = a + 1; b < s.candidate_nodes.size(); ++b) {
      closest = std::min(
          closest, (s.mesh.nodes.col(s.candidate_nodes[a]) - s.mesh.nodes.col(s.candidate_nodes[b])).norm());
    }
  }
  EXPECT_GT(closest, 0.2 * typical);
}

TEST(SceneShipped, LiverIsThePapersPha02Size) {
  expect_scene({"liver.yaml",
                409,
                1330,
                24,
                {0.1987, 0.1497, 0.0800},
                9.6345e-4,
                MaterialModel::kCorotational,
                100e3});
}

TEST(SceneShipped, TissueIsThePapersPha01Size) {
  expect_scene({"tissue.yaml",
                819,
                2267,
                73,
                {0.1509, 0.1029, 0.0100},
                1.1549e-4,
                MaterialModel::kCorotational,
                100e3});
  const Scene s = load_scene(scene_file("tissue.yaml"));
  for (Index i : s.fixed_nodes) EXPECT_NEAR(s.mesh.nodes(1, i), 0.0, 1e-12) << "fixed along the edge y = 0";
  // candidates: {auto: 20, clearance: 0.02}: no grasp within 2 cm of the clamp.
  ASSERT_EQ(s.candidate_nodes.size(), 20u);
  for (Index c : s.candidate_nodes) {
    for (Index f : s.fixed_nodes) EXPECT_GE((s.mesh.nodes.col(c) - s.mesh.nodes.col(f)).norm(), 0.02);
  }
}

TEST(SceneShipped, BeamIsClampedAtXZero) {
  expect_scene({"beam.yaml", 1025, 3840, 25, {0.1, 0.01, 0.01}, 1e-5, MaterialModel::kLinear, 100e3});
  const Scene s = load_scene(scene_file("beam.yaml"));
  for (Index i : s.fixed_nodes) EXPECT_NEAR(s.mesh.nodes(0, i), 0.0, 1e-12);
  EXPECT_EQ(s.mesh.node_groups.at("free_end").size(), 25u);
}

TEST(SceneShipped, RefinedLiverHasAbout20kTets) {
  expect_scene({"liver_fine.yaml",
                4200,
                19595,
                142,
                {0.1993, 0.1499, 0.0800},
                9.8961e-4,
                MaterialModel::kCorotational,
                100e3});
}

TEST(SceneShipped, PaperSection51LiverIsLinearAt1000MPa) {
  expect_scene(
      {"liver_s51.yaml", 254, 750, 15, {0.1984, 0.1493, 0.0800}, 9.4330e-4, MaterialModel::kLinear, 1e9});
}

TEST(SceneShipped, FixedPatchOfTheLiverIsItsFlatBottom) {
  const Scene s = load_scene(scene_file("liver.yaml"));
  const double zmin = s.mesh.nodes.row(2).minCoeff();
  for (Index i : s.fixed_nodes) EXPECT_NEAR(s.mesh.nodes(2, i), zmin, 1e-9);
  EXPECT_EQ(s.name, "liver");
  EXPECT_FALSE(s.description.empty());
  EXPECT_EQ(s.mesh_path, scene_file("liver.msh"));
}

TEST(SceneShipped, BeamMeshesForRefinementStudies) {
  // The same beam at three refinements (cells 20x2x2, 40x4x4, 60x6x6).
  for (const auto& [file, tets] :
       {std::pair{"beam_coarse.msh", 480}, {"beam.msh", 3840}, {"beam_fine.msh", 12960}}) {
    const TetMesh m = read_mesh(scene_file(file));
    EXPECT_EQ(m.num_tets(), tets) << file;
    EXPECT_TRUE(m.node_groups.contains("fixed_end")) << file;
    EXPECT_TRUE(m.node_groups.contains("free_end")) << file;
  }
}

TEST(SceneShipped, EveryYamlInConfigScenesLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(scene_file(""))) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW({ (void)load_scene(entry.path()); });
    ++count;
  }
  EXPECT_GE(count, 5);
}

TEST(SceneShipped, LoadingIsDeterministic) {
  const Scene a = load_scene(scene_file("liver.yaml"));
  const Scene b = load_scene(scene_file("liver.yaml"));
  EXPECT_EQ(a.candidate_nodes, b.candidate_nodes);
  EXPECT_EQ(a.feature_nodes, b.feature_nodes);
  EXPECT_EQ(a.tags_of(a.candidate_nodes).size(), 20u);
}

}  // namespace
}  // namespace softgrasp::fem
