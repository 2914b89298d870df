// The control law on its own: the QP's optimum when no bound is active, each
// bound (per-axis step box, displacement box and ball, workspace box,
// predicted grasp force) and its flag, one common scale for all arms, zero
// always feasible, bad data as a Status, setup errors that name the field,
// and no allocation per step.

#include "softgrasp/control/control_law.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <string>

#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::control {
namespace {

constexpr int kFeatures = 5;

// A J with a dominant diagonal in the first rows: each grasp axis moves some
// feature, as on a tissue, plus a deterministic coupling.
Eigen::MatrixXd jacobian(int num_grasps) {
  const Eigen::Index ng = 3 * num_grasps;
  Eigen::MatrixXd j(3 * kFeatures, ng);
  for (Eigen::Index r = 0; r < j.rows(); ++r) {
    for (Eigen::Index c = 0; c < ng; ++c) j(r, c) = 0.1 * std::sin(1.0 + 0.7 * r + 1.3 * c);
  }
  for (Eigen::Index c = 0; c < ng; ++c) j(c, c) += 1.0;
  return j;
}

Limits wide() {
  Limits l;
  l.step_m = 1.0;
  l.displacement_m = 1.0;
  l.workspace_min_m = {-10.0, -10.0, -10.0};
  l.workspace_max_m = {10.0, 10.0, 10.0};
  l.grasp_force_n = 1e6;
  return l;
}

Settings without_force() {
  Settings s;
  s.force_scaling = false;
  return s;
}

Settings only_step_box() {
  Settings s;
  s.displacement_box = s.workspace_box = s.norm_scaling = s.force_scaling = false;
  return s;
}

struct Case {
  explicit Case(int num_grasps = 1, const Settings& s = {}, const Limits& l = wide())
      : law(Dimensions{kFeatures, num_grasps}, s, l), state(law.make_state()), j(jacobian(num_grasps)) {
    error = Eigen::VectorXd::Zero(3 * kFeatures);
    w_gg_inverse = 100.0 * Eigen::MatrixXd::Identity(3 * num_grasps, 3 * num_grasps);  // N/m
  }
  Status step() { return law.step(j, error, state, &w_gg_inverse); }
  [[nodiscard]] Eigen::VectorXd unconstrained() const {
    const Eigen::MatrixXd q =
        j.transpose() * j + law.settings().damping * Eigen::MatrixXd::Identity(j.cols(), j.cols());
    return q.ldlt().solve(j.transpose() * error);
  }

  ControlLaw law;
  GraspState state;
  Eigen::MatrixXd j;
  Eigen::VectorXd error;
  Eigen::MatrixXd w_gg_inverse;
};

TEST(ControlLawStep, NoActiveBoundGivesTheDampedLeastSquaresStep) {
  Case c(2);
  c.error.setConstant(1e-3);
  ASSERT_EQ(c.step(), Status::kOk);
  const Result& r = c.law.result();
  EXPECT_LT((r.step - c.unconstrained()).norm(), 1e-12);
  EXPECT_EQ(r.limited, 0u);
  EXPECT_EQ(r.scale, 1.0);
  EXPECT_LT((r.force_increment - c.w_gg_inverse * r.step).norm(), 1e-12);
  c.law.advance(c.state);
  EXPECT_EQ(c.state.travel, r.step);
  EXPECT_EQ(c.state.position, r.step);
  EXPECT_EQ(c.state.grasp_force, r.force_increment);
  c.state.close_grasp();
  EXPECT_EQ(c.state.travel.norm(), 0.0);
  EXPECT_EQ(c.state.grasp_force.norm(), 0.0);
}

TEST(ControlLawStep, StepBoxPerAxisWithoutNormScaling) {
  Limits l = wide();
  l.step_m = 1e-4;
  Case c(1, only_step_box(), l);
  c.error.setConstant(1e-2);
  ASSERT_EQ(c.step(), Status::kOk);
  const Eigen::VectorXd& u = c.law.result().step;
  EXPECT_NEAR(u.cwiseAbs().maxCoeff(), 1e-4, 1e-18);  // the box is active
  EXPECT_GT(u.norm(), 1e-4);                          // and only the box: no norm scaling
  EXPECT_EQ(c.law.result().scale, 1.0);
  EXPECT_EQ(c.law.result().limited, 0u);
  EXPECT_EQ(c.law.result().force_increment.norm(), 0.0);  // force_scaling off: not computed
  // The limits may change between steps.
  l.step_m = 5e-5;
  ASSERT_TRUE(c.law.update_limits(l));
  ASSERT_EQ(c.step(), Status::kOk);
  EXPECT_NEAR(c.law.result().step.cwiseAbs().maxCoeff(), 5e-5, 1e-18);
  l.step_m = -1.0;
  EXPECT_FALSE(c.law.update_limits(l));
  EXPECT_EQ(c.law.limits().step_m, 5e-5);
}

TEST(ControlLawStep, NormScalingIsOneCommonScaleForAllArms) {
  Limits l = wide();
  l.step_m = 1e-4;
  Case c(2, without_force(), l);
  c.error.setConstant(1e-2);
  c.error.segment<3>(3) *= 0.1;  // arm 1's features need less motion
  ASSERT_EQ(c.step(), Status::kOk);
  const Result& r = c.law.result();
  EXPECT_NE(r.limited & limit::kStep, 0u);
  EXPECT_LT(r.scale, 1.0);
  const double n0 = r.step.segment<3>(0).norm(), n1 = r.step.segment<3>(3).norm();
  EXPECT_LE(std::max(n0, n1), 1e-4 * (1.0 + 1e-12));
  EXPECT_NEAR(std::max(n0, n1), 1e-4, 1e-16);  // the longer arm's step reaches the ball
  // The same scale for both arms: the direction of the QP's joint step is kept.
  Case box(2, only_step_box(), l);
  box.error = c.error;
  ASSERT_EQ(box.step(), Status::kOk);
  EXPECT_LT((r.step - r.scale * box.law.result().step).norm(), 1e-18);
}

TEST(ControlLawStep, DisplacementBoxAndBallFromTheGraspPoint) {
  Limits l = wide();
  l.displacement_m = 2e-3;
  Case c(1, without_force(), l);
  c.error.setConstant(1e-1);
  c.state.travel = Eigen::Vector3d(1.5e-3, 1.0e-3, 0.0);  // already 1.8 mm out
  ASSERT_EQ(c.step(), Status::kOk);
  c.law.advance(c.state);
  EXPECT_NE(c.law.result().limited & limit::kDisplacement, 0u);
  EXPECT_NEAR(c.state.travel.norm(), 2e-3, 1e-15);
  EXPECT_LE(c.state.travel.cwiseAbs().maxCoeff(), 2e-3);
}

TEST(ControlLawStep, WorkspaceBoxBoundsTheNewPosition) {
  Limits l = wide();
  l.workspace_max_m[2] = 0.1005;  // m
  Case c(1, without_force(), l);
  c.state.position = Eigen::Vector3d(0.0, 0.0, 0.1);
  c.error.setConstant(1e-2);
  ASSERT_EQ(c.step(), Status::kOk);
  EXPECT_NE(c.law.result().limited & limit::kWorkspace, 0u);
  c.law.advance(c.state);
  EXPECT_LE(c.state.position.z(), 0.1005 + 1e-15);
  EXPECT_NEAR(c.state.position.z(), 0.1005, 1e-15);
}

TEST(ControlLawStep, PredictedGraspForceIsBounded) {
  Limits l = wide();
  l.grasp_force_n = 0.5;
  Case c(1, {}, l);
  c.error.setConstant(1e-2);
  c.state.grasp_force = Eigen::Vector3d(0.3, 0.0, 0.0);
  ASSERT_EQ(c.step(), Status::kOk);
  EXPECT_NE(c.law.result().limited & limit::kForce, 0u);
  c.law.advance(c.state);
  EXPECT_NEAR(c.state.grasp_force.norm(), 0.5, 1e-12);
  EXPECT_LT((c.law.result().force_increment - c.w_gg_inverse * c.law.result().step).norm(), 1e-15);
}

TEST(ControlLawStep, ZeroStaysFeasibleOutsideABound) {
  // Travel beyond the displacement box (a limit tightened): the box keeps 0,
  // so the QP is solved and the step does not go further out.
  Limits l = wide();
  l.displacement_m = 1e-3;
  Settings s = only_step_box();
  s.displacement_box = true;
  Case d(1, s, l);
  d.state.travel = Eigen::Vector3d(2e-3, 0.0, 0.0);
  d.error.setConstant(1e-2);
  ASSERT_EQ(d.step(), Status::kOk);
  EXPECT_LE(d.law.result().step.x(), 0.0);
}

TEST(ControlLawStep, BadDataIsAStatus) {
  Case c(1);
  c.error.setConstant(1e-3);
  EXPECT_EQ(c.law.step(c.j, Eigen::VectorXd::Zero(3), c.state, &c.w_gg_inverse), Status::kInvalidInput);
  EXPECT_EQ(c.law.step(c.j, c.error, c.state, nullptr), Status::kInvalidInput);  // force_scaling needs W_gg⁻¹
  GraspState small{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  EXPECT_EQ(c.law.step(c.j, c.error, small, &c.w_gg_inverse), Status::kInvalidInput);
  c.j(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.step(), Status::kInvalidInput);
  EXPECT_EQ(c.law.result().qp_status, qp::Status::invalid_input);
  EXPECT_EQ(c.law.result().step.norm(), 0.0);
  EXPECT_EQ(to_string(Status::kQpFailed), "qp_failed");
  // Without force scaling W_gg⁻¹ is not needed.
  Case p(1, only_step_box());
  p.error.setConstant(1e-3);
  EXPECT_EQ(p.law.step(p.j, p.error, p.state), Status::kOk);
}

TEST(ControlLawSetup, ErrorsNameTheField) {
  const auto message = [](const Dimensions& d, const Settings& s, const Limits& l) {
    try {
      ControlLaw law(d, s, l);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message({0, 1}, {}, wide()).find("num_features"), std::string::npos);
  EXPECT_NE(message({1, 0}, {}, wide()).find("num_grasps"), std::string::npos);
  Settings s;
  s.damping = -1.0;
  EXPECT_NE(message({1, 1}, s, wide()).find("damping"), std::string::npos);
  Limits l = wide();
  l.step_m = 0.0;
  EXPECT_NE(message({1, 1}, {}, l).find("step_m"), std::string::npos);
  l = wide();
  l.workspace_min_m[1] = 20.0;
  EXPECT_NE(message({1, 1}, {}, l).find("workspace_min_m"), std::string::npos);
  EXPECT_EQ(message({1, 1}, only_step_box(), l), "(no error)");  // the box is off: not checked
  l = wide();
  l.grasp_force_n = 0.0;
  EXPECT_NE(message({1, 1}, {}, l).find("grasp_force_n"), std::string::npos);
  l = wide();
  l.displacement_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(message({1, 1}, {}, l).find("displacement_m"), std::string::npos);
}

TEST(ControlLawAllocation, StepAdvanceAndResetAllocateNothing) {
  Limits l = wide();
  l.step_m = 1e-4;
  l.grasp_force_n = 0.05;
  Case c(2, {}, l);
  c.error.setConstant(1e-2);
  std::size_t allocations = 0;
  {
    softgrasp::test_support::AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      if (c.step() != Status::kOk) break;
      c.law.advance(c.state);
    }
    (void)c.law.update_limits(l);
    c.law.reset();
    allocations = counter.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(c.state.travel.norm(), 0.0);
  EXPECT_LE(c.state.grasp_force.segment<3>(0).norm(), 0.05 * (1.0 + 1e-12));
}

TEST(ControlLawBall, MaxScaleInBall) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_EQ(max_scale_in_ball(zero, Eigen::Vector3d(0.5, 0, 0), 1.0), 1.0);
  EXPECT_DOUBLE_EQ(max_scale_in_ball(zero, Eigen::Vector3d(2.0, 0, 0), 1.0), 0.5);
  EXPECT_EQ(max_scale_in_ball(zero, zero, 1.0), 1.0);
  // Outside already: inwards up to the closest approach, outwards not at all.
  EXPECT_DOUBLE_EQ(max_scale_in_ball(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(-0.5, 0, 0), 1.0), 1.0);
  EXPECT_EQ(max_scale_in_ball(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0.5, 0, 0), 1.0), 0.0);
}

}  // namespace
}  // namespace softgrasp::control
