// The IK's round trip over random configurations, its behaviour at the
// UR5e's three singularities, beyond reach, at a joint limit and on bad input.
#include "softgrasp/kinematics/ik_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "kinematics_test_support.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/kinematics/forward_kinematics.hpp"

namespace softgrasp::kinematics {
namespace {

using testing::joints;
using testing::ur5e;

constexpr double kPi = std::numbers::pi;

IkResult solve_for(IkSolver& ik, const JointVector& q_target, const JointVector& seed) {
  const Eigen::Isometry3d t = forward(ik.model(), q_target);
  return ik.solve(t.translation(), Eigen::Quaterniond(t.linear()), seed);
}

// The achieved pose, measured again by forward kinematics (not from the result's residuals).
void expect_reaches(const IkSolver& ik, const JointVector& q_target, const IkResult& r) {
  const Eigen::Isometry3d want = forward(ik.model(), q_target);
  const Eigen::Isometry3d got = forward(ik.model(), r.joints);
  EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6);
  EXPECT_LT(testing::rotation_angle(got.linear(), want.linear()), 1e-6);
}

double min_singular_value(const ArmModel& model, const JointVector& q, const IkSettings& s) {
  Eigen::Matrix<double, 6, 1> w;
  w << Eigen::Vector3d::Constant(s.position_weight), Eigen::Vector3d::Constant(s.orientation_weight);
  return Eigen::JacobiSVD<Jacobian>(w.asDiagonal() * jacobian(model, q)).singularValues()[5];
}

// 2000 random configurations 0.3 rad inside the limits, seeds up to 0.3 rad
// away per joint. Every one away from the damping band (σ_min ≥ ε) must
// converge. Inside the band a seed that far can need the damped, linearly
// converging steps for longer than the cap: there the test asks for a
// finite result that converged, stopped (kNotConverged) or found another
// branch outside the limits, and for most of them to converge.
TEST(IkSolver, RoundTripFromPerturbedSeeds) {
  IkSolver ik(ur5e());
  std::mt19937 rng(2024);
  int checked = 0, near_singular = 0, near_singular_converged = 0, max_iterations = 0;
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = testing::random_joints(ur5e(), rng, 0.3);
    const JointVector seed = testing::perturbed(q, rng, 0.3);
    const IkResult r = solve_for(ik, q, seed);
    ASSERT_TRUE(r.joints.allFinite());
    EXPECT_LE(r.iterations, ik.settings().max_iterations);
    if (min_singular_value(ur5e(), q, ik.settings()) < ik.settings().singular_threshold) {
      ++near_singular;
      if (r.status == IkStatus::kConverged) {
        ++near_singular_converged;
        expect_reaches(ik, q, r);
      }
      continue;
    }
    ++checked;
    ASSERT_EQ(r.status, IkStatus::kConverged) << "q " << q.transpose() << " seed " << seed.transpose();
    EXPECT_LE(r.position_error_m, ik.settings().position_tolerance_m);
    EXPECT_LE(r.orientation_error_rad, ik.settings().orientation_tolerance_rad);
    expect_reaches(ik, q, r);
    max_iterations = std::max(max_iterations, r.iterations);
  }
  EXPECT_GE(checked, 1000);
  EXPECT_GE(near_singular_converged, near_singular * 3 / 4);
  RecordProperty("near_singular", near_singular);
  RecordProperty("near_singular_converged", near_singular_converged);
  RecordProperty("max_iterations", max_iterations);
  EXPECT_LE(max_iterations, 15);
}

// The same with a base pose, a tool and a θ offset: the IK works in the cell frame at the TCP.
TEST(IkSolver, RoundTripWithBaseAndTool) {
  IkSolver ik{ArmModel(testing::ur5e_with_base_and_tool())};
  std::mt19937 rng(99);
  int checked = 0;
  for (int n = 0; n < 300; ++n) {
    const JointVector q = testing::random_joints(ik.model(), rng, 0.3);
    if (min_singular_value(ik.model(), q, ik.settings()) < ik.settings().singular_threshold) continue;
    const IkResult r = solve_for(ik, q, testing::perturbed(q, rng, 0.2));
    ASSERT_EQ(r.status, IkStatus::kConverged) << q.transpose();
    expect_reaches(ik, q, r);
    ++checked;
  }
  EXPECT_GE(checked, 200);
}

// A per-cycle move (seed 0.01 rad away), anywhere inside the limits,
// singular band included: converged in a few iterations.
TEST(IkSolver, IncrementalMoveTakesFewIterations) {
  IkSolver ik(ur5e());
  std::mt19937 rng(5);
  int converged = 0;
  for (int n = 0; n < 500; ++n) {
    const JointVector q = testing::random_joints(ur5e(), rng, 0.3);
    const IkResult r = solve_for(ik, q, testing::perturbed(q, rng, 0.01));
    if (r.status != IkStatus::kConverged) continue;
    ++converged;
    expect_reaches(ik, q, r);
    EXPECT_LE(r.iterations, 6);
  }
  EXPECT_GE(converged, 495);
}

// Inside the band the undamped step is taken once it is small, so a
// reachable pose there converges; with the pure damping law
// (undamped_step_rad = 0) the same solves stop at the cap.
TEST(IkSolver, SmallStepsInsideTheSingularBandAreUndamped) {
  IkSettings pure;
  pure.undamped_step_rad = 0.0;
  IkSolver gated(ur5e()), law_only(ur5e(), pure);
  const JointVector q = joints(0.4, -1.3, 1.2, -0.6, 0.004, 0.7);  // 0.23° from the wrist singularity
  ASSERT_LT(min_singular_value(ur5e(), q, gated.settings()), gated.settings().singular_threshold);
  const JointVector seed = q + JointVector::Constant(0.01);
  const IkResult r = solve_for(gated, q, seed);
  EXPECT_EQ(r.status, IkStatus::kConverged);
  EXPECT_EQ(r.damping, 0.0);
  EXPECT_EQ(solve_for(law_only, q, seed).status, IkStatus::kNotConverged);
}

TEST(IkSolver, SeedAtTheSolutionTakesNoStep) {
  IkSolver ik(ur5e());
  const JointVector q = joints(0.3, -1.2, 1.5, -0.8, 1.1, 0.4);
  const IkResult r = solve_for(ik, q, q);
  EXPECT_EQ(r.status, IkStatus::kConverged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.joints, q);
}

// At a singular configuration the target stays reachable (it is its own
// pose), and a target just off it asks for motion along the lost
// direction. Either way: finite, bounded steps, done within the cap.
void expect_tame_near(const JointVector& singular) {
  IkSolver ik(ur5e());
  ASSERT_LT(min_singular_value(ur5e(), singular, ik.settings()), 1e-9)
      << "not singular: " << singular.transpose();
  std::mt19937 rng(3);
  const Eigen::Isometry3d at = forward(ur5e(), singular);
  for (int n = 0; n < 50; ++n) {
    const JointVector seed = testing::perturbed(singular, rng, 0.2);
    for (const double offset_m : {0.0, 1e-3, 1e-2}) {
      const Eigen::Vector3d target =
          at.translation() + offset_m * Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
      const IkResult r = ik.solve(target, Eigen::Quaterniond(at.linear()), seed);
      ASSERT_TRUE(r.joints.allFinite());
      EXPECT_LE(r.iterations, ik.settings().max_iterations);
      EXPECT_LE((r.joints - seed).cwiseAbs().maxCoeff(),
                ik.settings().max_step_rad * ik.settings().max_iterations);
      EXPECT_THAT(r.status, ::testing::AnyOf(IkStatus::kConverged, IkStatus::kNotConverged));
      if (r.status == IkStatus::kConverged) {
        EXPECT_LE(r.position_error_m, ik.settings().position_tolerance_m);
      }
    }
  }
}

TEST(IkSolver, WristSingularityStaysFinite) { expect_tame_near(joints(0.4, -1.3, 1.2, -0.6, 0.0, 0.7)); }

TEST(IkSolver, StretchedElbowStaysFinite) { expect_tame_near(joints(-0.2, -0.9, 0.0, -1.1, 1.3, 0.2)); }

// Shoulder singularity of the UR arms: the wrist centre on the axis of the
// base joint, a2 cos q2 + a3 cos(q2 + q3) + d5 sin(q2 + q3 + q4) = 0.
TEST(IkSolver, ShoulderSingularityStaysFinite) {
  const double q2 = -1.0;
  const double q23 = -std::acos(0.425 * std::cos(q2) / -0.3922);  // a2 cos q2 + a3 cos q23 = 0
  expect_tame_near(joints(0.5, q2, q23 - q2, -q23, 1.0, -0.4));
}

TEST(IkSolver, BeyondReachIsNotConverged) {
  IkSolver ik(ur5e());
  const JointVector seed = joints(0.3, -1.2, 1.5, -0.8, 1.1, 0.4);
  const Eigen::Isometry3d here = forward(ur5e(), seed);
  const IkResult r = ik.solve(Eigen::Vector3d(1.5, 0.8, 0.5), Eigen::Quaterniond(here.linear()), seed);
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  EXPECT_TRUE(r.joints.allFinite());
  EXPECT_LE(r.iterations, ik.settings().max_iterations);
  EXPECT_GT(r.position_error_m, 0.5);
}

TEST(IkSolver, TooFarForTheCapIsNotConverged) {
  IkSettings settings;
  settings.max_iterations = 2;
  IkSolver ik(ur5e(), settings);
  const JointVector q = joints(0.3, -1.2, 1.5, -0.8, 1.1, 0.4);
  const IkResult r = solve_for(ik, q, q + JointVector::Constant(0.8));
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  EXPECT_EQ(r.iterations, 2);
}

TEST(IkSolver, SolutionOutsideALimitIsRefusedNamingTheJoint) {
  ArmParameters p = ur5e_parameters();
  p.joints[3].upper_rad = -1.0;  // wrist 1 may not pass −1 rad
  IkSolver ik{ArmModel(p)};
  const JointVector q = joints(0.3, -1.2, 1.5, -0.8, 1.1, 0.4);  // the target needs q4 = −0.8
  const JointVector seed = joints(0.35, -1.25, 1.45, -1.05, 1.15, 0.35);
  const IkResult r = solve_for(ik, q, seed);
  EXPECT_EQ(r.status, IkStatus::kJointLimit);
  EXPECT_EQ(r.joint, 3);
  EXPECT_NEAR(r.joints[3], -0.8, 1e-6);  // reported as found, not clipped
  EXPECT_EQ(to_string(r.status), "joint_limit");
}

TEST(IkSolver, BadInputIsInvalid) {
  IkSolver ik(ur5e());
  const JointVector q = joints(0.3, -1.2, 1.5, -0.8, 1.1, 0.4);
  const Eigen::Isometry3d t = forward(ur5e(), q);
  const Eigen::Vector3d p = t.translation();
  const Eigen::Quaterniond o(t.linear());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JointVector bad_seed = q;
  bad_seed[2] = nan;
  Eigen::Quaterniond longer = o;
  longer.coeffs() *= 1.01;
  const IkResult cases[] = {
      ik.solve(Eigen::Vector3d(nan, 0, 0), o, q),
      ik.solve(p, Eigen::Quaterniond(nan, 0, 0, 0), q),
      ik.solve(p, longer, q),
      ik.solve(p, Eigen::Quaterniond(0, 0, 0, 0), q),
      ik.solve(p, o, bad_seed),
      ik.solve(Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0), o, q),
  };
  for (const IkResult& r : cases) {
    EXPECT_EQ(r.status, IkStatus::kInvalidInput);
    EXPECT_EQ(r.iterations, 0);
  }
  Eigen::Quaterniond nearly = o;
  nearly.coeffs() *= 1.0 + 1e-7;  // within quaternion_norm_tolerance: normalised, accepted
  EXPECT_EQ(ik.solve(p, nearly, q).status, IkStatus::kConverged);
}

TEST(IkSolver, BadSettingsNameTheField) {
  IkSettings s;
  s.max_iterations = 0;
  EXPECT_THROW(
      {
        try {
          IkSolver ik(ur5e(), s);
        } catch (const core::InputError& e) {
          EXPECT_THAT(e.what(), ::testing::HasSubstr("ik.max_iterations: expected an integer >= 1"));
          throw;
        }
      },
      core::InputError);
  s = {};
  s.singular_threshold = -1;
  EXPECT_THROW(IkSolver(ur5e(), s), core::InputError);
  s = {};
  s.max_damping = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(IkSolver(ur5e(), s), core::InputError);
}

TEST(RotationVector, SmallAndLargeAngles) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  for (const double angle : {0.0, 1e-12, 1e-6, 0.5, 3.0, kPi - 1e-9}) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis));
    EXPECT_LT((rotation_vector(q) - angle * axis).norm(), 1e-12 + 1e-12 * angle) << angle;
    // −q is the same rotation.
    EXPECT_LT((rotation_vector(Eigen::Quaterniond(-q.coeffs())) - angle * axis).norm(),
              1e-12 + 1e-12 * angle);
  }
}

}  // namespace
}  // namespace softgrasp::kinematics
