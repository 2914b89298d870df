#pragma once
// The immutable model of a 6-DOF serial arm: its Denavit–Hartenberg chain,
// joint limits, tool frame and base pose, built and validated once at setup
// (Pinocchio's Model; the per-call state lives in the users, e.g. IkSolver).
//
// Convention: standard (classic, Denavit & Hartenberg 1955 / Spong) DH, not
// Craig's modified DH. Link i's transform, from frame i−1 to frame i, is
//   T_i(q_i) = Rot_z(θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i),
//   θ_i = q_i + theta_offset_i,
// so joint i turns about the z axis of frame i−1. Why standard: the arm
// makers publish their tables in it (Universal Robots' "DH parameters for
// calculations of kinematics and dynamics", the UR5e factory below), and
// copying a published table without re-deriving it is where DH mistakes
// are avoided.
//
// Frames: cell ← base (ArmParameters::base) ← frame 0 = base ... frame 6 =
// flange ← TCP (ArmParameters::tool). Joint positions q are in rad, lengths
// in m. Everything is fixed-size: nothing here allocates after construction.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string_view>

namespace softgrasp::kinematics {

inline constexpr int kNumJoints = 6;

/// Joint positions [rad] (or speeds [rad/s], accelerations [rad/s²]), joint 0 first (the base joint).
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
/// Geometric Jacobian in the cell frame: rows 0–2 linear velocity of the
/// TCP [m/s], rows 3–5 angular velocity [rad/s], per joint speed [rad/s].
using Jacobian = Eigen::Matrix<double, 6, kNumJoints>;

/// One link of the standard DH table.
struct DhParameters {
  double a_m = 0.0;               ///< a_i: along x_i, from z_{i−1} to z_i [m]
  double alpha_rad = 0.0;         ///< α_i: about x_i, from z_{i−1} to z_i [rad]
  double d_m = 0.0;               ///< d_i: along z_{i−1}, from x_{i−1} to x_i [m]
  double theta_offset_rad = 0.0;  ///< θ_i = q_i + theta_offset_rad [rad]
};

struct JointParameters {
  DhParameters dh;
  double lower_rad = 0.0;                ///< lowest allowed q_i [rad] (< upper_rad)
  double upper_rad = 0.0;                ///< highest allowed q_i [rad]
  double max_speed_rad_s = 0.0;          ///< |q̇_i| limit [rad/s] (> 0)
  double max_acceleration_rad_s2 = 0.0;  ///< |q̈_i| limit [rad/s²] (> 0)
};

struct ArmParameters {
  std::array<JointParameters, kNumJoints> joints{};
  /// Flange (frame 6) → TCP: the pose of the TCP in the flange frame [m].
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  /// Cell ← arm base (frame 0): the pose of the base in the cell frame [m].
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
};

class ArmModel {
 public:
  /// Validates `parameters`; throws core::InputError naming the field as
  /// "<field_prefix>.joints[2].lower_rad: expected ..., got ..." (every DH
  /// value finite, lower < upper and both finite, speed and acceleration
  /// finite and > 0, tool and base rigid transforms with finite entries).
  explicit ArmModel(const ArmParameters& parameters, std::string_view field_prefix = "kinematics");

  [[nodiscard]] const ArmParameters& parameters() const noexcept { return parameters_; }
  [[nodiscard]] const JointParameters& joint(int i) const noexcept {
    return parameters_.joints[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] const Eigen::Isometry3d& tool() const noexcept { return parameters_.tool; }
  [[nodiscard]] const Eigen::Isometry3d& base() const noexcept { return parameters_.base; }

  [[nodiscard]] const JointVector& lower_rad() const noexcept { return lower_rad_; }
  [[nodiscard]] const JointVector& upper_rad() const noexcept { return upper_rad_; }
  [[nodiscard]] const JointVector& max_speed_rad_s() const noexcept { return max_speed_rad_s_; }
  [[nodiscard]] const JointVector& max_acceleration_rad_s2() const noexcept {
    return max_acceleration_rad_s2_;
  }
  /// cos α_i and sin α_i, computed once for the forward kinematics.
  [[nodiscard]] const JointVector& cos_alpha() const noexcept { return cos_alpha_; }
  [[nodiscard]] const JointVector& sin_alpha() const noexcept { return sin_alpha_; }

  /// The first joint of `q` outside [lower_rad, upper_rad] (a NaN is
  /// outside), or −1 if every joint is inside.
  [[nodiscard]] int first_joint_outside_limits(const JointVector& q) const noexcept;

 private:
  ArmParameters parameters_;
  JointVector lower_rad_, upper_rad_, max_speed_rad_s_, max_acceleration_rad_s2_;
  JointVector cos_alpha_, sin_alpha_;
};

/// The Universal Robots UR5e: its published standard DH table (d1 = 0.1625,
/// a2 = −0.425, a3 = −0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 m;
/// α = π/2, 0, 0, π/2, −π/2, 0), limits ±2π rad (elbow ±π), speeds π rad/s,
/// accelerations 2π rad/s² (conservative), tool and base identity. It is the
/// example arm of the tests, the benchmark and the example config, not a
/// calibration of any one robot.
[[nodiscard]] ArmParameters ur5e_parameters();

}  // namespace softgrasp::kinematics
