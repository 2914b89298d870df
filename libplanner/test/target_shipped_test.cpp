// The example targets shipped in config/targets/ for the liver scene: this
// file is also their generator (config/targets/README.md). Normally it
// regenerates them in memory and checks that the shipped files are exactly
// that, and that both load and give sensible targets. With
//   SOFTGRASP_WRITE_TARGETS=1 planner_tests --gtest_filter='TargetShipped.*'
// it first (re)writes the files.

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::planner {
namespace {

// Every parameter of the example, as config/targets/README.md states them.
constexpr fem::Tag kLoadedNodeTag = 284;      // candidate #0 of liver.yaml (candidates: {auto: 20})
const Eigen::Vector3d kForce(0.0, 0.0, 2.0);  // N, lifting the right lobe's tip
constexpr int kLoadSteps = 4;
constexpr int kKeyPoints = 8;
constexpr std::uint64_t kKeyPointSeed = 2026;
constexpr int kKeyPointPool = 2000;
constexpr int kCloudPoints = 6000;
constexpr std::uint64_t kCloudSeed = 2027;
constexpr double kCloudNoise = 0.5e-3;  // m, isotropic Gaussian
constexpr std::uint64_t kNoiseSeed = 2028;

std::filesystem::path key_point_file() {
  return std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/targets/liver_lift_keypoints.csv";
}
std::filesystem::path cloud_file() {
  return std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/targets/liver_lift_cloud.ply";
}

struct LiverExample {
  fem::Index node = -1;
  Eigen::Matrix3Xd deformed;
  std::vector<cloud::KeyPoint> keys;
  Eigen::Matrix3Xd cloud;
};

LiverExample make_liver_example() {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& rest = scene.mesh.nodes;
  LiverExample ex;
  ex.node = scene.mesh.node_index(kLoadedNodeTag).value();
  fem::Loads loads;
  loads.forces.push_back({ex.node, kForce});
  fem::StaticSettings settings;
  settings.load_steps = kLoadSteps;
  const fem::StaticResult solved =
      fem::solve_static(scene.mesh, scene.material, scene.fixed_nodes, loads, settings);
  EXPECT_TRUE(solved.converged()) << solved.message;
  ex.deformed = rest + solved.displacement;

  // Markers: kKeyPoints material points of the surface spread by farthest-
  // point sampling over a uniform sample; now at rest, target deformed.
  const auto pool = cloud::sample_surface_points(scene.surface, rest, kKeyPointPool, kKeyPointSeed);
  const Eigen::Matrix3Xd pool_rest = cloud::surface_point_positions(pool, rest);
  const Eigen::Matrix3Xd pool_deformed = cloud::surface_point_positions(pool, ex.deformed);
  std::vector<fem::Index> all(pool.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<fem::Index>(i);
  for (const fem::Index i : fem::farthest_point_sampling(pool_rest, all, kKeyPoints)) {
    ex.keys.push_back({pool_rest.col(i), pool_deformed.col(i), 0});
  }

  // A depth-camera-like cloud of the whole deformed surface.
  ex.cloud = cloud::surface_point_positions(
      cloud::sample_surface_points(scene.surface, ex.deformed, kCloudPoints, kCloudSeed), ex.deformed);
  cloud::SplitMix64 noise(kNoiseSeed);
  for (Eigen::Index j = 0; j < ex.cloud.cols(); ++j) {
    for (int a = 0; a < 3; ++a) ex.cloud(a, j) += kCloudNoise * noise.normal();
  }
  return ex;
}

const LiverExample& example() {
  static const LiverExample ex = [] {
    LiverExample e = make_liver_example();
    const char* write = std::getenv("SOFTGRASP_WRITE_TARGETS");
    if (write != nullptr && std::string(write) == "1") {
      std::filesystem::create_directories(key_point_file().parent_path());
      test_support::write_text(
          key_point_file(),
          cloud::format_key_points(e.keys, "liver.yaml, 2 N along +z on node tag 284; see README.md"));
      cloud::write_point_cloud(
          cloud_file(), e.cloud,
          {cloud::CloudFormat::kPly, true, false,
           "softgrasp liver.yaml, 2 N along +z on node tag 284, 0.5 mm noise; see README.md"});
    }
    return e;
  }();
  return ex;
}

TEST(TargetShipped, LoadedNodeIsTheFirstCandidate) {
  const fem::Scene& scene = test_support::liver_scene();
  EXPECT_EQ(scene.candidate_nodes.at(0), example().node);
  const double lift = (example().deformed.col(example().node) - scene.mesh.nodes.col(example().node)).norm();
  EXPECT_NEAR(lift, 0.0273, 0.001);  // the README's "≈ 2.7 cm"
}

TEST(TargetShipped, KeyPointFileIsTheGeneratedOne) {
  const auto shipped = cloud::read_key_points(key_point_file());
  ASSERT_EQ(shipped.size(), example().keys.size());
  for (std::size_t i = 0; i < shipped.size(); ++i) {
    EXPECT_LT((shipped[i].current - example().keys[i].current).norm(), 1e-12) << "row " << i;
    EXPECT_LT((shipped[i].target - example().keys[i].target).norm(), 1e-12) << "row " << i;
  }
}

TEST(TargetShipped, CloudFileIsTheGeneratedOne) {
  const cloud::PointCloud shipped = cloud::read_point_cloud(cloud_file());
  ASSERT_EQ(shipped.size(), example().cloud.cols());
  // float32 on disk: ≤ 2⁻²⁴ × 0.1 m ≈ 6 nm.
  EXPECT_LT((shipped.points - example().cloud).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(TargetShipped, KeyPointTargetLoads) {
  const fem::Scene& scene = test_support::liver_scene();
  const FeatureTarget t = load_target(scene, key_point_file());
  EXPECT_EQ(t.size(), kKeyPoints);
  EXPECT_GT(t.max_displacement(), 5e-3);
}

TEST(TargetShipped, CloudTargetLoadsAndMatchesTheForwardSolve) {
  const fem::Scene& scene = test_support::liver_scene();
  const FeatureTarget t = load_target(scene, cloud_file());
  ASSERT_EQ(t.size(), static_cast<int>(scene.feature_nodes.size()));
  double worst = 0.0;
  double largest = 0.0;
  for (const FeaturePoint& f : t.features) {
    const Eigen::Vector3d truth = example().deformed.col(f.node) - scene.mesh.nodes.col(f.node);
    largest = std::max(largest, truth.norm());
    worst = std::max(worst, (f.displacement() - truth).norm());
  }
  std::printf("shipped cloud: %s; feature error max %.2f mm of %.1f mm (%.1f %%), %.0f ms\n",
              t.diagnostics.registration_message.c_str(), 1e3 * worst, 1e3 * largest, 100.0 * worst / largest,
              t.diagnostics.elapsed_ms);
  EXPECT_LT(worst, 0.15 * largest);
}

}  // namespace
}  // namespace softgrasp::planner
