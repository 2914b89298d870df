// Forward kinematics of the UR5e against poses worked out by hand from its
// DH table, against a second composition of the DH links (elementary
// rotations and translations, not the closed-form matrix), and the Jacobian
// against finite differences of the forward kinematics.
#include "softgrasp/kinematics/forward_kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "kinematics_test_support.hpp"

namespace softgrasp::kinematics {
namespace {

using testing::joints;
using testing::ur5e;

constexpr double kPi = std::numbers::pi;
// UR5e's DH lengths [m], for the hand-worked poses.
constexpr double kD1 = 0.1625, kA2 = -0.425, kA3 = -0.3922, kD4 = 0.1333, kD5 = 0.0997, kD6 = 0.0996;

Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

void expect_pose(const Eigen::Isometry3d& got, const Eigen::Vector3d& position,
                 const Eigen::Matrix3d& rotation) {
  EXPECT_LT((got.translation() - position).norm(), 1e-12) << got.translation().transpose();
  EXPECT_LT((got.linear() - rotation).cwiseAbs().maxCoeff(), 1e-12) << got.linear();
}

// q = 0: every link rotation is Rot_x(α), whose product is Rot_x(π/2); the
// flange sits at (a2 + a3, −(d4 + d6), d1 − d5), UR's published zero pose.
TEST(ForwardKinematics, Ur5eZeroPose) {
  const Eigen::Isometry3d t = forward(ur5e(), JointVector::Zero());
  expect_pose(t, {kA2 + kA3, -(kD4 + kD6), kD1 - kD5}, rx(kPi / 2));
  EXPECT_NEAR(t.translation().x(), -0.8172, 1e-12);
  EXPECT_NEAR(t.translation().y(), -0.2329, 1e-12);
  EXPECT_NEAR(t.translation().z(), 0.0628, 1e-12);
}

// Upright (q2 = q4 = −π/2): both arm links point up, R = Rot_x(π/2) Rot_z(−π).
TEST(ForwardKinematics, Ur5eUpright) {
  const Eigen::Isometry3d t = forward(ur5e(), joints(0, -kPi / 2, 0, -kPi / 2, 0, 0));
  Eigen::Matrix3d r;
  r << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  expect_pose(t, {0.0, -(kD4 + kD6), kD1 - kA2 - kA3 + kD5}, r);
  EXPECT_NEAR(t.translation().z(), 1.0794, 1e-12);
}

// The base joint turns the zero pose about the base z axis.
TEST(ForwardKinematics, Ur5eBaseQuarterTurn) {
  const Eigen::Isometry3d t = forward(ur5e(), joints(kPi / 2, 0, 0, 0, 0, 0));
  expect_pose(t, {kD4 + kD6, kA2 + kA3, kD1 - kD5}, rz(kPi / 2) * rx(kPi / 2));
}

// Wrist 2 at π/2 swings d6 into −x: flange at (a2 + a3 − d6, −d4, d1 − d5).
TEST(ForwardKinematics, Ur5eWrist2QuarterTurn) {
  const Eigen::Isometry3d t = forward(ur5e(), joints(0, 0, 0, 0, kPi / 2, 0));
  expect_pose(t, {kA2 + kA3 - kD6, -kD4, kD1 - kD5}, rx(kPi / 2) * rx(kPi / 2) * rz(kPi / 2) * rx(-kPi / 2));
}

// T_i = Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α) composed from its four factors.
Eigen::Isometry3d composed(const ArmParameters& p, const JointVector& q) {
  Eigen::Isometry3d t = p.base;
  for (int i = 0; i < kNumJoints; ++i) {
    const DhParameters& dh = p.joints[static_cast<std::size_t>(i)].dh;
    t = t * Eigen::AngleAxisd(q[i] + dh.theta_offset_rad, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, dh.d_m) * Eigen::Translation3d(dh.a_m, 0, 0) *
        Eigen::AngleAxisd(dh.alpha_rad, Eigen::Vector3d::UnitX());
  }
  return t * p.tool;
}

TEST(ForwardKinematics, MatchesComposedLinksWithBaseToolAndOffset) {
  const ArmParameters p = testing::ur5e_with_base_and_tool();
  const ArmModel model(p);
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = testing::random_joints(model, rng);
    const Eigen::Isometry3d want = composed(p, q);
    const Eigen::Isometry3d got = forward(model, q);
    ASSERT_LT((got.matrix() - want.matrix()).cwiseAbs().maxCoeff(), 1e-12) << q.transpose();
  }
}

TEST(ForwardKinematics, BaseAndToolComposeOutside) {
  const ArmParameters p = testing::ur5e_with_base_and_tool();
  ArmParameters bare = p;
  bare.base.setIdentity();
  bare.tool.setIdentity();
  const JointVector q = joints(0.1, -1.2, 0.8, -0.4, 1.1, 2.0);
  const Eigen::Isometry3d want = p.base * forward(ArmModel(bare), q) * p.tool;
  EXPECT_LT((forward(ArmModel(p), q).matrix() - want.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

// Column i: [dp/dq_i; ω_i] by central differences, ω from the rotation
// vector of R(q + h e_i) R(q − h e_i)ᵀ over 2h (cell frame).
Jacobian finite_difference_jacobian(const ArmModel& model, const JointVector& q) {
  constexpr double kH = 1e-6;
  Jacobian j;
  for (int i = 0; i < kNumJoints; ++i) {
    JointVector plus = q, minus = q;
    plus[i] += kH;
    minus[i] -= kH;
    const Eigen::Isometry3d tp = forward(model, plus), tm = forward(model, minus);
    j.col(i).head<3>() = (tp.translation() - tm.translation()) / (2 * kH);
    const Eigen::AngleAxisd w(tp.linear() * tm.linear().transpose());
    j.col(i).tail<3>() = w.axis() * w.angle() / (2 * kH);
  }
  return j;
}

TEST(Jacobian, MatchesFiniteDifferences) {
  for (const ArmParameters& p : {ur5e_parameters(), testing::ur5e_with_base_and_tool()}) {
    const ArmModel model(p);
    std::mt19937 rng(11);
    for (int n = 0; n < 200; ++n) {
      const JointVector q = testing::random_joints(model, rng);
      const Jacobian want = finite_difference_jacobian(model, q);
      ASSERT_LT((jacobian(model, q) - want).cwiseAbs().maxCoeff(), 1e-8) << q.transpose();
    }
  }
}

TEST(Jacobian, ForwardWithJacobianAgreesWithBoth) {
  const ArmModel model(testing::ur5e_with_base_and_tool());
  const JointVector q = joints(-0.5, -1.0, 1.4, 0.3, -0.9, 0.6);
  Jacobian j;
  const Eigen::Isometry3d t = forward_with_jacobian(model, q, j);
  EXPECT_EQ(t.matrix(), forward(model, q).matrix());
  EXPECT_EQ(j, jacobian(model, q));
}

}  // namespace
}  // namespace softgrasp::kinematics
