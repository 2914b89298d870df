#pragma once
// The shipped liver scene (1,330 tetrahedra, 20 candidates, 75 features) as
// a test fixture, loaded once per process, with forward FEM deformations of
// it and clouds sampled from its surface. Header-only; link softgrasp::cloud.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::test_support {

/// config/scenes/liver.yaml, loaded once per process.
inline const fem::Scene& liver_scene() {
  static const fem::Scene scene = fem::load_scene(scene_file("liver.yaml"));
  return scene;
}

/// Nodal positions of the liver after a forward nonlinear static solve
/// (the scene's corotational material) with `force` (N) on candidate
/// `candidate` (index into Scene::candidate_nodes).
inline Eigen::Matrix3Xd deformed_liver(int candidate, const Eigen::Vector3d& force) {
  const fem::Scene& scene = liver_scene();
  fem::Loads loads;
  loads.forces.push_back({scene.candidate_nodes.at(static_cast<std::size_t>(candidate)), force});
  fem::StaticSettings settings;
  settings.load_steps = 4;
  const fem::StaticResult r =
      fem::solve_static(scene.mesh, scene.material, scene.fixed_nodes, loads, settings);
  EXPECT_TRUE(r.converged()) << r.message;
  return scene.mesh.nodes + r.displacement;
}

/// The default test deformation: 2 N lifting the tip of the right lobe
/// (candidate 0, ~2.7 cm at the loaded node).
inline const Eigen::Matrix3Xd& liver_lifted() {
  static const Eigen::Matrix3Xd x = deformed_liver(0, Eigen::Vector3d(0.0, 0.0, 2.0));
  return x;
}

/// `count` uniform samples of the liver surface at positions `x`.
inline Eigen::Matrix3Xd surface_cloud(const Eigen::Matrix3Xd& x, int count, std::uint64_t seed) {
  const fem::Scene& scene = liver_scene();
  return cloud::surface_point_positions(cloud::sample_surface_points(scene.surface, x, count, seed), x);
}

/// A fresh directory under the system temp dir named after the running
/// test (kept after the test for inspection).
inline std::filesystem::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   (std::string("softgrasp_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace softgrasp::test_support
