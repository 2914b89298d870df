// Deformable registration of the liver onto clouds made by forward FEM.
//
// Tolerance, stated: over the scene's 75 feature nodes, the error of the
// recovered displacement δ_f^r is below 10 % of the largest feature
// displacement for a noise-free cloud (measured ≈ 5 %) and below 15 % with
// 1 mm Gaussian noise (measured ≈ 5–10 %); RMS below 3 % / 5 %.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/planner/registration.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::planner {
namespace {

struct FeatureError {
  double max_truth = 0.0;  // largest true feature displacement (m)
  double max_error = 0.0;  // largest error of the recovered displacement (m)
  double rms_error = 0.0;
};

FeatureError feature_error(const Eigen::Matrix3Xd& truth, const Eigen::Matrix3Xd& registered,
                           const Eigen::Matrix3Xd& current) {
  const fem::Scene& scene = test_support::liver_scene();
  FeatureError e;
  double sq = 0.0;
  for (const fem::Index n : scene.feature_nodes) {
    const Eigen::Vector3d dt = truth.col(n) - current.col(n);
    const Eigen::Vector3d dr = registered.col(n) - current.col(n);
    e.max_truth = std::max(e.max_truth, dt.norm());
    e.max_error = std::max(e.max_error, (dt - dr).norm());
    sq += (dt - dr).squaredNorm();
  }
  e.rms_error = std::sqrt(sq / static_cast<double>(scene.feature_nodes.size()));
  return e;
}

Eigen::Matrix3Xd with_noise(Eigen::Matrix3Xd cloud, double sigma, std::uint64_t seed) {
  cloud::SplitMix64 rng(seed);
  for (Eigen::Index j = 0; j < cloud.cols(); ++j) {
    for (int a = 0; a < 3; ++a) cloud(a, j) += sigma * rng.normal();
  }
  return cloud;
}

const fem::Model& liver_model() {
  static const fem::Model model(test_support::liver_scene().mesh, test_support::liver_scene().material,
                                test_support::liver_scene().fixed_nodes);
  return model;
}

void report(const char* name, const RegistrationResult& r, const FeatureError& e) {
  std::printf(
      "%s: %d iterations, Chamfer %.3f → %.3f mm (cloud→surface %.3f → %.3f mm); feature error max %.2f mm "
      "(%.1f %% of %.1f mm), RMS %.2f mm\n",
      name, r.iterations, 1e3 * r.chamfer_before.distance, 1e3 * r.chamfer_after.distance,
      1e3 * r.chamfer_before.a_to_b, 1e3 * r.chamfer_after.a_to_b, 1e3 * e.max_error,
      100.0 * e.max_error / e.max_truth, 1e3 * e.max_truth, 1e3 * e.rms_error);
}

TEST(RegistrationLiver, RecoversForwardFemDeformation) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& truth = test_support::liver_lifted();
  const Eigen::Matrix3Xd cloud = test_support::surface_cloud(truth, 5000, 7);
  const RegistrationResult r = register_deformable(liver_model(), scene.surface, scene.mesh.nodes, cloud);
  const FeatureError e = feature_error(truth, r.positions, scene.mesh.nodes);
  report("noise-free, 5000 points", r, e);
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_GT(e.max_truth, 0.02);
  EXPECT_LT(e.max_error, 0.10 * e.max_truth);
  EXPECT_LT(e.rms_error, 0.03 * e.max_truth);
  // Chamfer after ≪ before; its cloud → surface half goes to ~0 (the node →
  // cloud half keeps a floor of about half the cloud spacing).
  EXPECT_LT(r.chamfer_after.distance, 0.4 * r.chamfer_before.distance);
  EXPECT_LT(r.chamfer_after.a_to_b, 0.05 * r.chamfer_before.a_to_b);
  EXPECT_EQ(r.num_inverted, 0);
  EXPECT_EQ(r.chamfer_history.size(), r.fit_history.size());
  EXPECT_DOUBLE_EQ(r.chamfer_history.front(), r.chamfer_before.distance);
  // Fixed nodes never move.
  for (const fem::Index n : scene.fixed_nodes) EXPECT_EQ(r.positions.col(n), scene.mesh.nodes.col(n));
}

TEST(RegistrationLiver, NoisyCloudOfAnotherDeformation) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd truth = test_support::deformed_liver(7, Eigen::Vector3d(1.0, -1.0, 2.0));
  const Eigen::Matrix3Xd cloud = with_noise(test_support::surface_cloud(truth, 5000, 8), 1e-3, 9);
  const RegistrationResult r = register_deformable(liver_model(), scene.surface, scene.mesh.nodes, cloud);
  const FeatureError e = feature_error(truth, r.positions, scene.mesh.nodes);
  report("1 mm noise, 5000 points", r, e);
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_GT(e.max_truth, 0.008);
  EXPECT_LT(e.max_error, 0.15 * e.max_truth);
  EXPECT_LT(e.rms_error, 0.05 * e.max_truth);
  EXPECT_LT(r.chamfer_after.distance, r.chamfer_before.distance);
}

TEST(RegistrationLiver, RestCloudLeavesTheModelAtRest) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd cloud = test_support::surface_cloud(scene.mesh.nodes, 3000, 10);
  const RegistrationResult r = register_deformable(liver_model(), scene.surface, scene.mesh.nodes, cloud);
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LT((r.positions - scene.mesh.nodes).colwise().norm().maxCoeff(), 1e-3);
}

TEST(RegistrationLiver, StartsFromADeformedCurrentState) {
  // Current = the lifted liver (held by its load); the cloud shows it back
  // at rest. The registration must bring it back, i.e. keep the holding load
  // and add springs on top, not snap back because f_int(current) ≠ 0.
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& current = test_support::liver_lifted();
  const Eigen::Matrix3Xd cloud = test_support::surface_cloud(scene.mesh.nodes, 5000, 11);
  const RegistrationResult r = register_deformable(liver_model(), scene.surface, current, cloud);
  const FeatureError e = feature_error(scene.mesh.nodes, r.positions, current);
  report("from the lifted state back to rest", r, e);
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LT(e.max_error, 0.10 * e.max_truth);

  // With a cloud of the current shape it stays where it is.
  const RegistrationResult same = register_deformable(liver_model(), scene.surface, current,
                                                      test_support::surface_cloud(current, 3000, 12));
  EXPECT_LT((same.positions - current).colwise().norm().maxCoeff(), 1.5e-3);
}

TEST(RegistrationLiver, PartialViewWithCloudToMeshSpringsOnly) {
  // A camera above the organ: only surface points facing up (+z) are seen.
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& truth = test_support::liver_lifted();
  const auto samples = cloud::sample_surface_points(scene.surface, truth, 8000, 13);
  std::vector<fem::SurfacePoint> visible;
  for (const auto& p : samples) {
    const auto& t = p.nodes;
    const Eigen::Vector3d n =
        (truth.col(t[1]) - truth.col(t[0])).cross(truth.col(t[2]) - truth.col(t[0])).normalized();
    if (n.z() > 0.3) visible.push_back(p);
  }
  const Eigen::Matrix3Xd cloud = cloud::surface_point_positions(visible, truth);
  ASSERT_LT(cloud.cols(), 6000);
  RegistrationOptions o;
  o.mesh_to_cloud_weight = 0.0;
  o.cloud_to_mesh_weight = 1.0;
  const RegistrationResult r = register_deformable(liver_model(), scene.surface, scene.mesh.nodes, cloud, o);
  const FeatureError e = feature_error(truth, r.positions, scene.mesh.nodes);
  report("partial (top) view, cloud→mesh only", r, e);
  EXPECT_LT(e.max_error, 0.15 * e.max_truth);
}

TEST(RegistrationErrors, RejectsBadInput) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd& rest = scene.mesh.nodes;
  const Eigen::Matrix3Xd cloud = test_support::surface_cloud(rest, 100, 1);
  EXPECT_THROW((void)register_deformable(liver_model(), scene.surface, rest, Eigen::Matrix3Xd(3, 0)),
               core::InputError);
  Eigen::Matrix3Xd nan_cloud = cloud;
  nan_cloud(1, 5) = std::nan("");
  EXPECT_THROW((void)register_deformable(liver_model(), scene.surface, rest, nan_cloud), core::InputError);
  EXPECT_THROW((void)register_deformable(liver_model(), scene.surface, rest.leftCols(10), cloud),
               core::InputError);
  RegistrationOptions o;
  o.mesh_to_cloud_weight = 0.0;
  o.cloud_to_mesh_weight = 0.0;
  EXPECT_THROW((void)register_deformable(liver_model(), scene.surface, rest, cloud, o), core::InputError);
  o = {};
  o.spring_stiffness = -1.0;
  EXPECT_THROW((void)register_deformable(liver_model(), scene.surface, rest, cloud, o), core::InputError);
}

}  // namespace
}  // namespace softgrasp::planner
