#pragma once
// Shared by the kinematics tests: the UR5e model, joint vectors, random
// joint positions inside the limits and the angle between two rotations.

#include <Eigen/Geometry>
#include <random>

#include "softgrasp/kinematics/arm_model.hpp"

namespace softgrasp::kinematics::testing {

/// The example arm, built once.
inline const ArmModel& ur5e() {
  static const ArmModel model(ur5e_parameters());
  return model;
}

/// The UR5e mounted off the cell origin, with a tool and a θ offset on joint 1.
inline ArmParameters ur5e_with_base_and_tool() {
  ArmParameters p = ur5e_parameters();
  p.base =
      Eigen::Translation3d(0.4, -0.2, 0.75) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  p.tool =
      Eigen::Translation3d(0.01, 0.0, 0.15) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 1).normalized());
  p.joints[1].dh.theta_offset_rad = 0.2;
  return p;
}

inline JointVector joints(double q1, double q2, double q3, double q4, double q5, double q6) {
  JointVector q;
  q << q1, q2, q3, q4, q5, q6;
  return q;
}

/// Uniform in [lower + margin, upper − margin] per joint [rad].
inline JointVector random_joints(const ArmModel& model, std::mt19937& rng, double margin = 0.0) {
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) {
    std::uniform_real_distribution<double> u(model.lower_rad()[i] + margin, model.upper_rad()[i] - margin);
    q[i] = u(rng);
  }
  return q;
}

/// Each joint moved by up to ±`amplitude` [rad].
inline JointVector perturbed(const JointVector& q, std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  JointVector out = q;
  for (int i = 0; i < kNumJoints; ++i) out[i] += u(rng);
  return out;
}

/// The angle of a bᵀ [rad].
inline double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

}  // namespace softgrasp::kinematics::testing
