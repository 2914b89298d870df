#pragma once
// Forward kinematics and the geometric Jacobian of an ArmModel: the pose of
// the TCP in the cell frame for joint positions q, and how it moves with q̇.
//
// Real-time contract: fixed-size Eigen types only; nothing here allocates
// or throws. Non-finite q gives non-finite results (callers validate).

#include <Eigen/Geometry>

#include "softgrasp/kinematics/arm_model.hpp"

namespace softgrasp::kinematics {

/// Cell ← TCP for joint positions `q` [rad]: base · T_1(q_1) ⋯ T_6(q_6) · tool.
[[nodiscard]] Eigen::Isometry3d forward(const ArmModel& model, const JointVector& q) noexcept;

/// The geometric Jacobian at `q` in the cell frame (arm_model.hpp,
/// Jacobian): column i = [z_{i−1} × (p_TCP − o_{i−1}); z_{i−1}], with
/// z_{i−1}, o_{i−1} the axis and origin of joint i in the cell frame.
[[nodiscard]] Jacobian jacobian(const ArmModel& model, const JointVector& q) noexcept;

/// forward() and jacobian() from one pass over the chain (what an
/// iterative IK needs per iteration); the Jacobian goes into `out`.
[[nodiscard]] Eigen::Isometry3d forward_with_jacobian(const ArmModel& model, const JointVector& q,
                                                      Jacobian& out) noexcept;

/// Frame i−1 → frame i of one standard DH link at joint position `q` [rad]
/// (arm_model.hpp, "Convention").
[[nodiscard]] Eigen::Isometry3d dh_link(const DhParameters& dh, double q) noexcept;

}  // namespace softgrasp::kinematics
