// IOS: the whole cloud → δ_f^r pipeline, and its input checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "softgrasp/cloud/point_cloud_io.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::planner {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

// Largest error of the recovered feature displacements, relative to the
// largest true one.
double relative_feature_error(const FeatureTarget& t, const Eigen::Matrix3Xd& truth) {
  const fem::Scene& scene = test_support::liver_scene();
  double worst = 0.0;
  double largest = 0.0;
  for (const FeaturePoint& f : t.features) {
    const Eigen::Vector3d d = truth.col(f.node) - scene.mesh.nodes.col(f.node);
    largest = std::max(largest, d.norm());
    worst = std::max(worst, (f.displacement() - d).norm());
  }
  return worst / largest;
}

cloud::PointCloud lifted_cloud(int n, std::uint64_t seed) {
  return {test_support::surface_cloud(test_support::liver_lifted(), n, seed), "lifted.ply", 0};
}

TEST(TargetCloud, PlyFileToFeatureTargets) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto path = test_support::test_dir() / "lifted.ply";
  cloud::write_point_cloud(path, lifted_cloud(4000, 1).points, {});
  const FeatureTarget t = load_target(scene, path);
  EXPECT_EQ(t.kind, TargetKind::kPointCloud);
  EXPECT_EQ(t.source, path.string());
  ASSERT_EQ(t.size(), static_cast<int>(scene.feature_nodes.size()));
  for (std::size_t i = 0; i < scene.feature_nodes.size(); ++i) {
    EXPECT_EQ(t.features[i].node, scene.feature_nodes[i]);
    EXPECT_EQ(t.features[i].current, scene.mesh.nodes.col(scene.feature_nodes[i]));
    EXPECT_EQ(t.features[i].target, t.registered_positions.col(scene.feature_nodes[i]));
    EXPECT_TRUE(t.features[i].lines.empty());
  }
  EXPECT_LT(relative_feature_error(t, test_support::liver_lifted()), 0.10);
  const TargetDiagnostics& d = t.diagnostics;
  EXPECT_EQ(d.cloud_points, 4000);
  EXPECT_FALSE(d.icp.has_value());
  EXPECT_LT(d.chamfer_after.distance, 0.5 * d.chamfer_before.distance);
  EXPECT_GT(d.registration_iterations, 0);
  EXPECT_EQ(d.registration_stop, RegistrationStop::kConverged);
  EXPECT_FALSE(d.registration_message.empty());
  EXPECT_GT(d.elapsed_ms, 0.0);
}

// A camera 40 cm above the organ, looking down.
Eigen::Isometry3d mesh_to_camera() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.02, -0.01, 0.40);
  return t;
}

// Hand-eye calibration good to 2° and 5 mm.
Eigen::Isometry3d rough_camera_to_mesh() {
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.linear() = Eigen::AngleAxisd(2.0 * std::numbers::pi / 180.0, Eigen::Vector3d(1, 1, 0).normalized())
                       .toRotationMatrix();
  error.translation() = Eigen::Vector3d(0.003, -0.004, 0.0);
  return error * mesh_to_camera().inverse();
}

TEST(TargetCloud, CameraFrameCalibratedByIcpOnTheRestShape) {
  // The recommended use of ICP: align a cloud of the organ at rest (before
  // the manipulation) once, then give that transform to every target cloud.
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Matrix3Xd rest_in_camera =
      cloud::transformed(test_support::surface_cloud(scene.mesh.nodes, 4000, 3), mesh_to_camera());
  cloud::IcpOptions calibration;
  calibration.initial = rough_camera_to_mesh();
  const cloud::IcpResult icp =
      cloud::icp_to_surface(rest_in_camera, scene.surface, scene.mesh.nodes, calibration);
  ASSERT_TRUE(icp.converged()) << icp.message;
  EXPECT_LT((icp.transform * mesh_to_camera()).translation().norm(), 1e-6);

  cloud::PointCloud cloud = lifted_cloud(4000, 2);
  cloud.points = cloud::transformed(cloud.points, mesh_to_camera());
  CloudTargetOptions o;
  o.cloud_to_mesh = icp.transform;
  const FeatureTarget t = cloud_target(scene, cloud, o);
  EXPECT_LT(relative_feature_error(t, test_support::liver_lifted()), 0.10);
}

TEST(TargetCloud, AlignOnTheDeformedCloudCorrectsExtrinsicsButIsBiased) {
  // ICP of the deformed cloud onto the undeformed surface (align = true)
  // removes the calibration error, but the deformation itself pulls the pose
  // (measured ≈ 1.3 mm and 0.9° on this target with the default 30 %
  // trimming), which the registration cannot undo near the fixed region.
  const fem::Scene& scene = test_support::liver_scene();
  cloud::PointCloud cloud = lifted_cloud(4000, 2);
  cloud.points = cloud::transformed(cloud.points, mesh_to_camera());
  CloudTargetOptions o;
  o.cloud_to_mesh = rough_camera_to_mesh();
  o.align = true;
  const FeatureTarget t = cloud_target(scene, cloud, o);
  ASSERT_TRUE(t.diagnostics.icp.has_value());
  EXPECT_TRUE(t.diagnostics.icp->converged()) << t.diagnostics.icp->message;
  const double err = relative_feature_error(t, test_support::liver_lifted());
  std::printf("align on the deformed cloud: %s; relative feature error %.1f %%\n",
              t.diagnostics.icp->message.c_str(), 100.0 * err);
  EXPECT_LT(err, 0.20);
}

TEST(TargetCloud, BadCloudsAreClearErrors) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto dir = test_support::test_dir();

  test_support::write_text(dir / "empty.ply", "");
  EXPECT_THAT(error_of([&] { (void)load_cloud_target(scene, dir / "empty.ply"); }),
              AllOf(HasSubstr("empty.ply"), HasSubstr("empty")));

  test_support::write_text(dir / "nan.xyz", "0 0 0\n0.01 0 0\nnan 0 0\n");
  EXPECT_THAT(error_of([&] { (void)load_cloud_target(scene, dir / "nan.xyz"); }),
              AllOf(HasSubstr("nan.xyz:3: "), HasSubstr("non-finite")));

  cloud::PointCloud few{test_support::surface_cloud(scene.mesh.nodes, 5, 1), "few.ply", 0};
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, few); }),
              AllOf(HasSubstr("few.ply: 5 point(s)"), HasSubstr("at least 10")));

  cloud::PointCloud far = lifted_cloud(500, 3);
  far.points.row(0).array() += 1.0;  // 1 m to the side
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, far); }),
              AllOf(HasSubstr("lifted.ply"), HasSubstr("centroid"), HasSubstr("wrong frame")));

  cloud::PointCloud millimetres = lifted_cloud(500, 4);
  millimetres.points *= 1000.0;
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, millimetres); }), HasSubstr("millimetres"));

  // A cloud of something else near the organ (a flat plate): it passes the
  // frame checks but cannot be fitted.
  cloud::PointCloud plate{Eigen::Matrix3Xd(3, 400), "plate.ply", 0};
  for (int i = 0; i < 400; ++i)
    plate.points.col(i) = Eigen::Vector3d(0.01 * (i % 20) - 0.1, 0.01 * (i / 20) - 0.1, 0.2);
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, plate); }),
              AllOf(HasSubstr("plate.ply"), HasSubstr("could not be fitted")));

  fem::Scene no_features = scene;
  no_features.feature_nodes.clear();
  EXPECT_THAT(error_of([&] { (void)cloud_target(no_features, lifted_cloud(500, 5)); }),
              HasSubstr("no feature points"));
}

TEST(TargetCloud, DegenerateCloudsAreRefused) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::Vector3d on_surface = scene.mesh.nodes.col(scene.feature_nodes.front());
  // 50 copies of one surface point.
  cloud::PointCloud same{Eigen::Matrix3Xd(3, 50), "same.ply", 0};
  for (int i = 0; i < 50; ++i) same.points.col(i) = on_surface;
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, same); }),
              AllOf(HasSubstr("same.ply: 50 points, but only 1 distinct"), HasSubstr("at least 10")));
  // 100 points on a line across the organ.
  cloud::PointCloud line{Eigen::Matrix3Xd(3, 100), "line.ply", 0};
  const cloud::Aabb box = cloud::bounding_box(scene.mesh.nodes);
  for (int i = 0; i < 100; ++i) line.points.col(i) = box.min + (box.max - box.min) * (i / 99.0);
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, line); }),
              AllOf(HasSubstr("line.ply: the 100 points lie on a line"), HasSubstr("a cloud of a surface")));
  // ... also after a rigid transform, with float rounding.
  cloud::PointCloud tilted = line;
  for (int i = 0; i < 100; ++i) {
    tilted.points.col(i) =
        (line.points.col(i) + Eigen::Vector3d(1e-9 * (i % 3), 0, 0)).cast<float>().cast<double>();
  }
  EXPECT_THAT(error_of([&] { (void)cloud_target(scene, tilted); }), HasSubstr("lie on a line"));
}

TEST(TargetCloud, LargeCloudsAreThinnedDeterministically) {
  const fem::Scene& scene = test_support::liver_scene();
  CloudTargetOptions o;
  o.max_points = 1500;
  const cloud::PointCloud big = lifted_cloud(4000, 7);
  const FeatureTarget a = cloud_target(scene, big, o);
  EXPECT_EQ(a.diagnostics.cloud_points, 1500);
  EXPECT_EQ(a.diagnostics.thinned_from, 4000);
  EXPECT_LT(relative_feature_error(a, test_support::liver_lifted()), 0.10);
  const FeatureTarget b = cloud_target(scene, big, o);
  EXPECT_EQ(a.registered_positions, b.registered_positions);
  // Below the limit nothing is thinned.
  const FeatureTarget c = cloud_target(scene, lifted_cloud(1000, 7), o);
  EXPECT_EQ(c.diagnostics.cloud_points, 1000);
  EXPECT_EQ(c.diagnostics.thinned_from, 0);
  // The default limit keeps what registration can use in seconds.
  EXPECT_EQ(CloudTargetOptions{}.max_points, kMaxRegistrationPoints);
}

TEST(TargetCloud, NonFinitePointsCanBeDropped) {
  const fem::Scene& scene = test_support::liver_scene();
  const auto dir = test_support::test_dir();
  Eigen::Matrix3Xd pts = lifted_cloud(3000, 6).points;
  pts.col(10).setConstant(std::numeric_limits<double>::quiet_NaN());
  cloud::write_point_cloud(dir / "organized.pcd", pts, {cloud::CloudFormat::kPcd, true, false, ""});
  CloudTargetOptions o;
  o.read.non_finite = cloud::NonFinitePolicy::kDrop;
  const FeatureTarget t = load_cloud_target(scene, dir / "organized.pcd", o);
  EXPECT_EQ(t.diagnostics.dropped_points, 1U);
  EXPECT_EQ(t.diagnostics.cloud_points, 2999);
  EXPECT_LT(relative_feature_error(t, test_support::liver_lifted()), 0.10);
}

}  // namespace
}  // namespace softgrasp::planner
