// The per-cycle calls allocate nothing: forward kinematics, the Jacobian,
// IK solves (converging, capped, beyond reach, singular, refused) and the limiter.
#include <gtest/gtest.h>

#include "softgrasp/kinematics/forward_kinematics.hpp"
#include "softgrasp/kinematics/ik_solver.hpp"
#include "softgrasp/kinematics/joint_motion_limiter.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::kinematics {
namespace {

TEST(Allocations, PerCycleCallsAllocateNothing) {
  const ArmModel model(ur5e_parameters());
  IkSolver ik(model);
  const JointMotionLimiter limiter(model);
  JointVector q;
  q << 0.3, -1.2, 1.5, -0.8, 1.1, 0.4;
  JointVector wrist = q;
  wrist[4] = 0.0;
  const Eigen::Isometry3d t = forward(model, q);
  const Eigen::Quaterniond o(t.linear());
  JointSetpoint s;
  s.position_rad = q;

  softgrasp::test_support::AllocationCounter counter;
  double sink = 0.0;
  for (int n = 0; n < 20; ++n) {
    sink += forward(model, q).translation().x();
    sink += jacobian(model, q)(0, 0);
    Jacobian j;
    sink += forward_with_jacobian(model, q, j).translation().y() + j(1, 1);
    sink += ik.solve(t.translation(), o, q + JointVector::Constant(0.2)).position_error_m;
    sink += ik.solve(Eigen::Vector3d(2.0, 0.0, 0.0), o, q).position_error_m;           // beyond reach
    sink += ik.solve(forward(model, wrist).translation(), o, wrist).position_error_m;  // singular
    sink += ik.solve(t.translation(), Eigen::Quaterniond(0, 0, 0, 0), q).position_error_m;
    const LimitedStep step = limiter.step(s, JointVector::Zero(), 1e-3);
    s = step.next;
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace softgrasp::kinematics
