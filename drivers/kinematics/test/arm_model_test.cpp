// ArmModel validation names the field; the UR5e factory holds the published table.
#include "softgrasp/kinematics/arm_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <numbers>

#include "softgrasp/core/error.hpp"

namespace softgrasp::kinematics {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string message_for(const std::function<void(ArmParameters&)>& edit,
                        std::string_view prefix = "kinematics") {
  ArmParameters p = ur5e_parameters();
  edit(p);
  try {
    ArmModel model(p, prefix);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ArmModel, Ur5eFactoryHoldsThePublishedTable) {
  const ArmModel m(ur5e_parameters());
  const double d[] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(m.joint(i).dh.d_m, d[i]);
    EXPECT_EQ(m.joint(i).dh.a_m, a[i]);
    EXPECT_EQ(m.joint(i).dh.alpha_rad, alpha[i]);
    EXPECT_EQ(m.upper_rad()[i], i == 2 ? kPi : 2 * kPi);
    EXPECT_EQ(m.lower_rad()[i], -m.upper_rad()[i]);
    EXPECT_EQ(m.max_speed_rad_s()[i], kPi);
  }
  EXPECT_TRUE(m.tool().isApprox(Eigen::Isometry3d::Identity()));
}

TEST(ArmModel, ErrorsNameTheField) {
  EXPECT_THAT(
      message_for([](ArmParameters& p) { p.joints[2].lower_rad = 4.0; }),
      HasSubstr(
          "kinematics.joints[2].lower_rad: expected a finite value below upper_rad (3.14159265), got 4"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.joints[0].dh.a_m = kNan; }),
              HasSubstr("kinematics.joints[0].dh.a_m: expected a finite value, got nan"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.joints[5].upper_rad = kNan; }),
              HasSubstr("kinematics.joints[5].upper_rad"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.joints[4].max_speed_rad_s = 0.0; }),
              HasSubstr("kinematics.joints[4].max_speed_rad_s: expected a finite value > 0 rad/s, got 0"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.joints[1].max_acceleration_rad_s2 = -1.0; }),
              HasSubstr("kinematics.joints[1].max_acceleration_rad_s2"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.tool.matrix()(0, 0) = 2.0; }),
              HasSubstr("kinematics.tool: expected a rotation part that is orthonormal"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.base.matrix()(1, 3) = kNan; }),
              HasSubstr("kinematics.base: expected a rigid transform with finite entries"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.base.matrix().row(3) << 0, 0, 0.5, 1; }),
              HasSubstr("kinematics.base: expected a last row of 0 0 0 1"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.base.linear() = -p.base.linear(); }),
              HasSubstr("determinant +1"));
  EXPECT_THAT(message_for([](ArmParameters& p) { p.joints[3].lower_rad = 7.0; }, "cell.yaml: arm.kinematics"),
              HasSubstr("cell.yaml: arm.kinematics.joints[3].lower_rad"));
}

TEST(ArmModel, FirstJointOutsideLimits) {
  const ArmModel m(ur5e_parameters());
  JointVector q = JointVector::Zero();
  EXPECT_EQ(m.first_joint_outside_limits(q), -1);
  q[2] = kPi;  // on the limit is inside
  EXPECT_EQ(m.first_joint_outside_limits(q), -1);
  q[4] = 7.0;
  q[2] = -3.2;
  EXPECT_EQ(m.first_joint_outside_limits(q), 2);
  q[2] = 0.0;
  EXPECT_EQ(m.first_joint_outside_limits(q), 4);
  q[4] = kNan;
  EXPECT_EQ(m.first_joint_outside_limits(q), 4);
}

}  // namespace
}  // namespace softgrasp::kinematics
