#pragma once
// An estimate of the tissue's whole configuration at a target, for the
// secant linearisation of the selection (docs/planner.md, "Linearisation").
//
// The selection predicts the feature motion of a grasp from W_fc. At rest
// (the paper's reading) that is the tangent at the start of the motion; on
// a thin sheet, whose response to a point load is mostly rotation, it
// mis-ranks grasps (docs/bench/planner.md). The secant rule
//     W̄ = ½ (W(x_0) + W(x*))
// (the trapezoid rule on δ_f = ∫ W(x(s)) dλ) needs the configuration x* at
// the target, which the target itself only gives at its feature points:
//   - IOS targets carry it: the registration's deformed model;
//   - IOK targets: the controller's model (the scene's law) solved with the
//     feature points prescribed at their targets, every other node free —
//     the least-strained configuration through the target features. A
//     barycentric feature is prescribed at its heaviest vertex (several
//     features on one vertex: their mean).
// Offline (planning) code: allocates; failures are reported, not thrown.

#include <Eigen/Core>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::planner {

struct TargetConfigurationOptions {
  /// Load increments of the Newton solve from rest (≥ 1).
  int load_steps = 2;
  /// Relative residual and displacement tolerances: a linearisation point
  /// needs far less than the world's 1e-8.
  double tolerance = 1e-6;
};

struct TargetConfiguration {
  /// Nodal positions (m), 3 × num_nodes; rest if !converged.
  Eigen::Matrix3Xd positions;
  /// True if the positions come from the target's registration (IOS).
  bool from_registration = false;
  /// Nodes prescribed (IOK).
  int prescribed_nodes = 0;
  bool converged = false;
  /// The solver's account (why it failed).
  std::string message;
  int newton_iterations = 0;
  double elapsed_ms = 0.0;
};

/// Throws core::InputError only for a target whose feature count or points do
/// not fit the scene's mesh (an internal inconsistency); a solve that does
/// not converge is `converged == false` with the message.
[[nodiscard]] TargetConfiguration estimate_target_configuration(
    const fem::Scene& scene, const FeatureTarget& target, const TargetConfigurationOptions& options = {});

}  // namespace softgrasp::planner
