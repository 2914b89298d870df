#pragma once
// Synthetic targets as the paper's §5.2 makes them: a forward nonlinear FEM
// solve of the scene under nodal forces ("random forces on boundary nodes
// to emulate manipulations performed by surgeons"), read off at feature
// nodes. For tests, the benchmark and the CLI's examples.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::sim {

struct SyntheticTarget {
  /// Feature points at the chosen nodes: current = rest, target = deformed.
  planner::FeatureTarget target;
  /// Nodal positions of the deformed state (m), 3 × num_nodes.
  Eigen::Matrix3Xd deformed;
  fem::StaticReport report;
};

/// Solves the scene (fixed nodes held) under `forces` with `material` (e.g.
/// the scene's, or Neo-Hookean for a target the controller's law did not
/// make) from rest, in `load_steps` increments. Features: `feature_nodes`
/// (internal indices; empty: scene.feature_nodes). Throws core::InputError if
/// the solve does not converge, core::InputError for bad forces.
[[nodiscard]] SyntheticTarget make_synthetic_target(const fem::Scene& scene,
                                                    std::span<const fem::NodalForce> forces,
                                                    const fem::MaterialParams& material,
                                                    std::span<const fem::Index> feature_nodes = {},
                                                    int load_steps = 4);

/// A FeatureTarget with features at `nodes`, current = positions `current`,
/// target = positions `target` (both 3 × num_nodes, m); `source` names it.
[[nodiscard]] planner::FeatureTarget node_target(const fem::Scene& scene, std::span<const fem::Index> nodes,
                                                 const Eigen::Matrix3Xd& current,
                                                 const Eigen::Matrix3Xd& target, std::string source);

}  // namespace softgrasp::sim
