// Rigid point-to-plane ICP: known transforms of liver surface samples.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "softgrasp/cloud/icp.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::cloud {
namespace {

// A 10° rotation about a tilted axis through the liver's centre, then 1 cm.
Eigen::Isometry3d known_motion() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(10.0 * std::numbers::pi / 180.0, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.006, -0.005, 0.006);  // 0.98 cm
  return t;
}

double rms(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return std::sqrt((a - b).colwise().squaredNorm().mean());
}

TEST(IcpLiver, RecoversRigidTransformOfSurfaceSample) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd truth = test_support::surface_cloud(scene.mesh.nodes, 3000, 21);
  const Eigen::Matrix3Xd moved = transformed(truth, known_motion());
  ASSERT_GT(rms(moved, truth), 5e-3);
  const IcpResult r = icp_to_surface(moved, scene.surface, scene.mesh.nodes);
  EXPECT_TRUE(r.converged()) << r.message;
  const double err = rms(transformed(moved, r.transform), truth);
  RecordProperty("icp_rms_error_m", std::to_string(err));
  std::printf("ICP (surface target): %d iterations, alignment RMS error %.3g m (from %.3g m), %s\n",
              r.iterations, err, rms(moved, truth), r.message.c_str());
  EXPECT_LT(err, 1e-4);
  EXPECT_LT((r.transform * known_motion()).translation().norm(), 1e-4);
  EXPECT_LT(r.rms_point_to_point, 1e-4);
  EXPECT_DOUBLE_EQ(r.inlier_fraction, 1.0);
}

TEST(IcpLiver, TrimmedIcpIgnoresOutliers) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd truth = test_support::surface_cloud(scene.mesh.nodes, 2000, 22);
  // 10 % clutter: a patch of "table" 3–5 cm below the organ.
  Eigen::Matrix3Xd with_clutter(3, 2200);
  with_clutter.leftCols(2000) = truth;
  SplitMix64 rng(5);
  for (int i = 2000; i < 2200; ++i) {
    with_clutter.col(i) = Eigen::Vector3d(0.2 * (rng.uniform() - 0.5), 0.15 * (rng.uniform() - 0.5),
                                          -0.07 - 0.02 * rng.uniform());
  }
  const Eigen::Matrix3Xd moved = transformed(with_clutter, known_motion());
  IcpOptions o;
  o.trim_fraction = 0.15;
  const IcpResult r = icp_to_surface(moved, scene.surface, scene.mesh.nodes, o);
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LT(rms(transformed(moved.leftCols(2000), r.transform), truth), 1e-4);
  EXPECT_NEAR(r.inlier_fraction, 0.85, 0.01);

  // Without trimming, the clutter drags the pose.
  const IcpResult plain = icp_to_surface(moved, scene.surface, scene.mesh.nodes);
  EXPECT_GT(rms(transformed(moved.leftCols(2000), plain.transform), truth), 1e-3);
}

TEST(IcpPoints, PcaNormalsOnAnotherSample) {
  // Target: a dense sample; source: an independent sample, moved. With PCA
  // normals the error is limited by the target's sampling (no exact
  // correspondences exist), a fraction of a millimetre here.
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd target = test_support::surface_cloud(scene.mesh.nodes, 8000, 23);
  const Eigen::Matrix3Xd truth = test_support::surface_cloud(scene.mesh.nodes, 1500, 24);
  const Eigen::Matrix3Xd moved = transformed(truth, known_motion());
  IcpOptions o;
  o.tolerance = 1e-7;
  const IcpResult r = icp_to_points(moved, target, o);
  EXPECT_TRUE(r.converged()) << r.message;
  const double err = rms(transformed(moved, r.transform), truth);
  std::printf("ICP (PCA-normal point target): alignment RMS error %.3g m\n", err);
  EXPECT_LT(err, 5e-4);
}

TEST(IcpErrors, OptionsAndDegenerateInput) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd src = test_support::surface_cloud(scene.mesh.nodes, 100, 1);
  IcpOptions bad;
  bad.trim_fraction = 0.95;
  EXPECT_THAT([&] { (void)icp_to_surface(src, scene.surface, scene.mesh.nodes, bad); },
              ::testing::ThrowsMessage<core::InputError>(::testing::HasSubstr("trim_fraction")));
  EXPECT_THROW((void)icp_to_surface(Eigen::Matrix3Xd(3, 0), scene.surface, scene.mesh.nodes),
               core::InputError);
  EXPECT_THROW((void)icp_to_points(src, src.leftCols(2)), core::InputError);

  // Every correspondence beyond the limit: a clear stop, not a wild pose.
  IcpOptions far;
  far.max_correspondence_distance = 1e-3;
  Eigen::Matrix3Xd lifted = src;
  lifted.row(2).array() += 0.5;
  const IcpResult r = icp_to_surface(lifted, scene.surface, scene.mesh.nodes, far);
  EXPECT_EQ(r.stop, IcpStop::kTooFewCorrespondences);
  EXPECT_TRUE(r.transform.isApprox(Eigen::Isometry3d::Identity()));
}

}  // namespace
}  // namespace softgrasp::cloud
