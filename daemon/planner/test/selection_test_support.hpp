#pragma once
// Shared by the selection and closed-loop tests: the shipped liver scene
// (1,330 tetrahedra, 20 candidates, 75 features), loaded once, and
// synthetic targets made by forward FEM with forces on candidate nodes
// (the paper's §5.2 protocol).

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <vector>

#include "libfem/scene.hpp"
#include "planner/synthetic_target.hpp"

namespace softgrasp::planner::test {

inline const fem::Scene& selection_liver() {
  static const fem::Scene scene = fem::load_scene(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/scenes/liver.yaml");
  return scene;
}

/// Forces (N) on candidates (indices into candidate_nodes), solved with the
/// scene's material unless `material` is given.
inline SyntheticTarget forced_target(const std::vector<std::pair<int, Eigen::Vector3d>>& loads,
                                     const fem::MaterialParams* material = nullptr) {
  const fem::Scene& scene = selection_liver();
  std::vector<fem::NodalForce> forces;
  for (const auto& [c, f] : loads) forces.push_back({scene.candidate_nodes.at(static_cast<std::size_t>(c)), f});
  return make_synthetic_target(scene, forces, material != nullptr ? *material : scene.material);
}

}  // namespace softgrasp::planner::test
