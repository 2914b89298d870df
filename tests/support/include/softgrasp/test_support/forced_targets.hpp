#pragma once
// Synthetic targets on the liver fixture made by forward FEM with forces on
// candidate nodes (the paper's §5.2 protocol). Header-only; link softgrasp::sim.

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "softgrasp/sim/synthetic_target.hpp"
#include "softgrasp/test_support/liver_fixtures.hpp"

namespace softgrasp::test_support {

/// Forces (N) on candidates (indices into candidate_nodes), solved with the
/// scene's material unless `material` is given.
inline sim::SyntheticTarget forced_target(const std::vector<std::pair<int, Eigen::Vector3d>>& loads,
                                          const fem::MaterialParams* material = nullptr) {
  const fem::Scene& scene = liver_scene();
  std::vector<fem::NodalForce> forces;
  for (const auto& [c, f] : loads)
    forces.push_back({scene.candidate_nodes.at(static_cast<std::size_t>(c)), f});
  return sim::make_synthetic_target(scene, forces, material != nullptr ? *material : scene.material);
}

}  // namespace softgrasp::test_support
