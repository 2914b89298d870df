// The limiter never exceeds the speed and acceleration limits, reaches its
// target exactly, does not overshoot one it can stop for, and says which
// joints it shaped.
#include "softgrasp/kinematics/joint_motion_limiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "softgrasp/core/error.hpp"

namespace softgrasp::kinematics {
namespace {

constexpr double kDt = 1e-3;
// Rounding slack on |v' − v| ≤ a dt and |v'| ≤ v_max (relative), and on
// positions [rad]: p + v dt may round past the target by an ulp.
constexpr double kSlack = 2e-9;
constexpr double kRounding = 1e-14;

struct Limits {
  JointVector speed, acceleration;
};

Limits some_limits() {
  Limits l;
  l.speed << 3.14, 3.14, 3.14, 2.0, 1.0, 0.5;
  l.acceleration << 6.28, 10.0, 3.0, 20.0, 1.0, 40.0;
  return l;
}

void expect_within_limits(const Limits& l, const JointSetpoint& before, const JointSetpoint& after) {
  for (int i = 0; i < kNumJoints; ++i) {
    ASSERT_LE(std::abs(after.velocity_rad_s[i]), l.speed[i] * (1 + kSlack)) << "joint " << i;
    ASSERT_LE(std::abs(after.velocity_rad_s[i] - before.velocity_rad_s[i]),
              l.acceleration[i] * kDt * (1 + kSlack))
        << "joint " << i;
    ASSERT_NEAR(after.position_rad[i] - before.position_rad[i], after.velocity_rad_s[i] * kDt, 1e-12);
  }
}

// From rest towards random targets: within the limits every period, each
// joint's distance to its target never grows and never changes sign, and
// every joint lands exactly on its target and stays there at rest.
TEST(JointMotionLimiter, ReachesTargetsExactlyWithinLimits) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    JointSetpoint s;
    JointVector target;
    for (int i = 0; i < kNumJoints; ++i) {
      s.position_rad[i] = u(rng);
      target[i] = trial == 0 ? s.position_rad[i] + 1e-9 : u(rng);  // trial 0: tiny moves
    }
    int periods = 0;
    for (; periods < 20000; ++periods) {
      const LimitedStep step = limiter.step(s, target, kDt);
      ASSERT_EQ(step.status, LimiterStatus::kOk);
      expect_within_limits(l, s, step.next);
      for (int i = 0; i < kNumJoints; ++i) {
        const double before = target[i] - s.position_rad[i], after = target[i] - step.next.position_rad[i];
        ASSERT_LE(std::abs(after), std::abs(before) + kRounding) << "joint " << i;
        ASSERT_FALSE(after * before < 0.0 && std::abs(after) > kRounding)
            << "overshoot, joint " << i << " by " << after << " period " << periods << " v "
            << s.velocity_rad_s[i] << " trial " << trial;
      }
      s = step.next;
      if (step.limited == 0 && s.velocity_rad_s.isZero()) break;
    }
    ASSERT_LT(periods, 20000);
    EXPECT_EQ(s.position_rad, target);  // exactly, not nearly
    const LimitedStep still = limiter.step(s, target, kDt);
    EXPECT_EQ(still.next.position_rad, target);
    EXPECT_TRUE(still.next.velocity_rad_s.isZero());
    EXPECT_EQ(still.limited, 0);
  }
}

// Time-optimal shape: a long move reaches v_max, a short one stays a triangle.
TEST(JointMotionLimiter, CruisesAtTheSpeedLimitOnALongMove) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  JointSetpoint s;
  const JointVector target = JointVector::Constant(10.0);
  JointVector fastest = JointVector::Zero();
  for (int n = 0; n < 3000; ++n) {
    s = limiter.step(s, target, kDt).next;
    fastest = fastest.cwiseMax(s.velocity_rad_s.cwiseAbs());
  }
  EXPECT_LT((fastest - l.speed).cwiseAbs().maxCoeff(), 1e-12);
}

// A target that jumps back while a joint moves fast: it brakes at the
// acceleration limit (overshooting, the one unavoidable case) and comes back.
TEST(JointMotionLimiter, TargetBehindAMovingJointBrakesAtTheLimit) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  JointSetpoint s;
  s.velocity_rad_s = l.speed;
  const JointVector target = JointVector::Zero();
  for (int n = 0; n < 20000; ++n) {
    const LimitedStep step = limiter.step(s, target, kDt);
    expect_within_limits(l, s, step.next);
    s = step.next;
  }
  EXPECT_EQ(s.position_rad, target);
  EXPECT_TRUE(s.velocity_rad_s.isZero());
}

TEST(JointMotionLimiter, FarTargetsStayFinite) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  const LimitedStep step = limiter.step(JointSetpoint{}, JointVector::Constant(1e300), kDt);
  EXPECT_EQ(step.status, LimiterStatus::kOk);
  EXPECT_LT((step.next.velocity_rad_s - l.acceleration * kDt).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(step.limited, 0x3f);
}

TEST(JointMotionLimiter, ReportsWhichJointsItShaped) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  JointSetpoint s;
  JointVector target = JointVector::Zero();
  target[1] = 0.5;   // far: limited
  target[4] = 1e-7;  // within one period of braking: lands
  const LimitedStep step = limiter.step(s, target, kDt);
  EXPECT_EQ(step.limited, 1u << 1);
  EXPECT_TRUE(step.joint_limited(1));
  EXPECT_FALSE(step.joint_limited(4));
  EXPECT_EQ(step.next.position_rad[4], 1e-7);
}

TEST(JointMotionLimiter, ModelLimitsAreUsed) {
  const ArmModel model(ur5e_parameters());
  const JointMotionLimiter limiter(model);
  EXPECT_EQ(limiter.max_speed_rad_s(), model.max_speed_rad_s());
  EXPECT_EQ(limiter.max_acceleration_rad_s2(), model.max_acceleration_rad_s2());
}

TEST(JointMotionLimiter, BadInputHoldsThePreviousSetpoint) {
  const Limits l = some_limits();
  const JointMotionLimiter limiter(l.speed, l.acceleration);
  JointSetpoint s;
  s.position_rad.setConstant(0.2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JointVector bad = JointVector::Zero();
  bad[3] = nan;
  for (const LimitedStep& step :
       {limiter.step(s, bad, kDt), limiter.step(s, JointVector::Zero(), 0.0),
        limiter.step(s, JointVector::Zero(), -kDt), limiter.step(s, JointVector::Zero(), nan)}) {
    EXPECT_EQ(step.status, LimiterStatus::kInvalidInput);
    EXPECT_EQ(step.next.position_rad, s.position_rad);
  }
  JointVector zero_speed = l.speed;
  zero_speed[2] = 0.0;
  EXPECT_THROW(JointMotionLimiter(zero_speed, l.acceleration), core::InputError);
}

// v_brake is the discrete braking curve: moving at it leaves exactly the
// distance that v_brake − a dt needs, and it meets v²/(2a) for long distances.
TEST(BrakingSpeed, IsTheDiscreteBrakingCurve) {
  const double a = 5.0;
  for (const double d : {1e-9, 5e-6, 1e-4, 0.01, 0.3, 2.0}) {
    const double v = braking_speed(d, a, kDt);
    if (v > a * kDt) {
      const double rest = d - v * kDt;
      EXPECT_NEAR(braking_speed(rest, a, kDt), v - a * kDt, 1e-9) << d;
    }
    EXPECT_NEAR(v, std::sqrt(2 * a * d), a * kDt) << d;
  }
  EXPECT_EQ(braking_speed(0.0, a, kDt), 0.0);
}

}  // namespace
}  // namespace softgrasp::kinematics
