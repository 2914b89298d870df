#pragma once
// Reference cases for comparing softgrasp's solver with CalculiX, and the
// small helpers every CalculiX test needs. Header-only; include from a
// libfem test. A comparison test is then:
//
//   #include "calculix_reference.hpp"
//   using namespace softgrasp::validation;
//
//   TEST(CalculixCompare, PaperSection51Linear) {
//     SOFTGRASP_REQUIRE_CALCULIX();
//     const test::ReferenceCase rc = test::paper_s51_case();
//     const CalculixSolution ref =
//         solve_with_calculix(test::calculix_job_dir(rc.name), "job", rc.scene.mesh, rc.ccx);
//     // softgrasp, same mesh, same fixed nodes (rc.ccx.fixed_nodes, internal
//     // indices), same loads (test::force_matrix(rc): 3 x n by internal index,
//     // or rc.ccx.nodal_forces by tag) and material (rc.ccx.material):
//     const Eigen::Matrix3Xd u = ...;
//     EXPECT_LT(relative_max_difference(u, ref.displacement), 1e-4);
//   }
//
// Cases (all on shipped scenes, so softgrasp reads the very same mesh):
//   paper_s51_case()             liver_s51 (750 tets), linear, E = 1000 MPa,
//                                ν = 0.3, 100 N along −z at one node.
//   beam_tip_load_case(...)      cantilever, total force spread equally over
//                                the free-end nodes; linear or Neo-Hookean.
//   liver_pull_case(...)         liver (1,330 tets), Neo-Hookean NLGEOM, a
//                                patch of surface nodes pulled by forces
//                                (large deformation, ~32 mm).
//   liver_lift_case(...)         liver, Neo-Hookean NLGEOM, a patch of surface
//                                nodes moved by a prescribed displacement (a
//                                position-controlled grasp).

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "softgrasp/fem/scene.hpp"
#include "softgrasp/test_support/test_files.hpp"
#include "softgrasp/validation/calculix.hpp"

/// Skips the current test, with the reason, when ccx is not installed.
#define SOFTGRASP_REQUIRE_CALCULIX()                                                                    \
  do {                                                                                                  \
    if (!::softgrasp::validation::calculix_available()) {                                               \
      GTEST_SKIP() << "CalculiX executable '" << ::softgrasp::validation::default_calculix_executable() \
                   << "' not found (apt-get install calculix-ccx, or set SOFTGRASP_CCX): skipping a "   \
                      "test that runs CalculiX";                                                        \
    }                                                                                                   \
  } while (false)

namespace softgrasp::validation::test {

namespace fs = std::filesystem;

using test_support::scene_file;
using test_support::ScratchRoot;

/// This process's scratch directory for CalculiX jobs:
/// $TMPDIR/softgrasp-ccx-PID (ctest runs tests in parallel processes).
inline const fs::path& calculix_scratch_root() {
  static const ScratchRoot root(fs::temp_directory_path() / ("softgrasp-ccx-" + std::to_string(::getpid())));
  return root.path();
}

/// A fresh, empty directory for one CalculiX job, `name` under
/// calculix_scratch_root().
inline fs::path calculix_job_dir(std::string_view name) {
  const fs::path dir = calculix_scratch_root() / std::string(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct ReferenceCase {
  std::string name;
  fem::Scene scene;
  /// Material, fixed nodes (= scene.fixed_nodes), loads, step settings.
  CalculixCase ccx;
  /// Internal indices of the loaded or prescribed nodes.
  std::vector<fem::Index> loaded_nodes;
};

/// The case's nodal forces as 3 × num_nodes by internal index (N).
inline Eigen::Matrix3Xd force_matrix(const ReferenceCase& rc) {
  return to_node_matrix(rc.scene.mesh, rc.ccx.nodal_forces);
}

/// The free surface node farthest from the cloud::centroid of the fixed nodes.
inline fem::Index farthest_free_surface_node(const fem::Scene& scene) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (fem::Index i : scene.fixed_nodes) c += scene.mesh.nodes.col(i);
  c /= static_cast<double>(scene.fixed_nodes.size());
  fem::Index best = -1;
  double best_d = -1.0;
  for (fem::Index i : scene.surface.nodes) {
    if (std::binary_search(scene.fixed_nodes.begin(), scene.fixed_nodes.end(), i)) continue;
    const double d = (scene.mesh.nodes.col(i) - c).squaredNorm();
    if (d > best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

/// Free surface nodes within `radius` (m) of node `center` (center included).
inline std::vector<fem::Index> surface_patch(const fem::Scene& scene, fem::Index center, double radius) {
  std::vector<fem::Index> patch;
  for (fem::Index i : scene.surface.nodes) {
    if (std::binary_search(scene.fixed_nodes.begin(), scene.fixed_nodes.end(), i)) continue;
    if ((scene.mesh.nodes.col(i) - scene.mesh.nodes.col(center)).norm() <= radius) patch.push_back(i);
  }
  return patch;
}

inline CalculixCase base_case(const fem::Scene& scene) {
  CalculixCase c;
  c.material = scene.material;
  c.fixed_nodes = scene.fixed_nodes;
  return c;
}

/// §5.1 of the paper: liver_s51.yaml (linear, E = 1000 MPa, ν = 0.3), 100 N
/// along −z at the free surface node farthest from the fixed patch.
inline ReferenceCase paper_s51_case() {
  ReferenceCase rc{"paper_s51", fem::load_scene(scene_file("liver_s51.yaml")), {}, {}};
  rc.ccx = base_case(rc.scene);
  const fem::Index node = farthest_free_surface_node(rc.scene);
  rc.loaded_nodes = {node};
  rc.ccx.nodal_forces[rc.scene.mesh.node_tags[node]] = Eigen::Vector3d(0.0, 0.0, -100.0);
  return rc;
}

/// Cantilever `scene_name` (beam.yaml; the meshes beam_coarse/beam/beam_fine
/// via `mesh_override`), total force `total_force` (N) spread equally over
/// the nodes of "free_end", material model `model` (E, ν from the scene).
/// Neo-Hookean runs NLGEOM.
inline ReferenceCase beam_tip_load_case(fem::MaterialModel model, const Eigen::Vector3d& total_force,
                                        std::string_view scene_name = "beam.yaml") {
  ReferenceCase rc{
      std::string("beam_") + std::string(to_string(model)), fem::load_scene(scene_file(scene_name)), {}, {}};
  rc.ccx = base_case(rc.scene);
  rc.ccx.material.model = model;
  rc.ccx.step.nonlinear = model != fem::MaterialModel::kLinear;
  rc.loaded_nodes = rc.scene.mesh.node_groups.at("free_end");
  for (fem::Index i : rc.loaded_nodes) {
    rc.ccx.nodal_forces[rc.scene.mesh.node_tags[i]] =
        total_force / static_cast<double>(rc.loaded_nodes.size());
  }
  return rc;
}

/// liver.yaml with the Neo-Hookean law (E = 100 kPa, ν = 0.3), NLGEOM: the
/// free surface nodes within `radius` of the node farthest from the fixed
/// patch share `total_force` (N), a dead load (fixed direction). The
/// default, 3 N along +z shared by the 6 nodes within 15 mm, lifts the tip of
/// the left lobe by ~32 mm (ccx: 6 increments, 0.4 s).
inline ReferenceCase liver_pull_case(const Eigen::Vector3d& total_force = Eigen::Vector3d(0.0, 0.0, 3.0),
                                     double radius = 0.015) {
  ReferenceCase rc{"liver_pull", fem::load_scene(scene_file("liver.yaml")), {}, {}};
  rc.ccx = base_case(rc.scene);
  rc.ccx.material.model = fem::MaterialModel::kNeoHookean;
  rc.ccx.step.nonlinear = true;
  rc.loaded_nodes = surface_patch(rc.scene, farthest_free_surface_node(rc.scene), radius);
  for (fem::Index i : rc.loaded_nodes) {
    rc.ccx.nodal_forces[rc.scene.mesh.node_tags[i]] =
        total_force / static_cast<double>(rc.loaded_nodes.size());
  }
  return rc;
}

/// liver.yaml with the Neo-Hookean law, NLGEOM: the free surface nodes within
/// `radius` of the node farthest from the fixed patch are moved by
/// `displacement` (m), as a position-controlled grasp would. The default
/// moves 8 nodes by 30 mm along +z (ccx: 6 increments, 0.3 s).
inline ReferenceCase liver_lift_case(const Eigen::Vector3d& displacement = Eigen::Vector3d(0.0, 0.0, 0.03),
                                     double radius = 0.02) {
  ReferenceCase rc{"liver_lift", fem::load_scene(scene_file("liver.yaml")), {}, {}};
  rc.ccx = base_case(rc.scene);
  rc.ccx.material.model = fem::MaterialModel::kNeoHookean;
  rc.ccx.step.nonlinear = true;
  rc.loaded_nodes = surface_patch(rc.scene, farthest_free_surface_node(rc.scene), radius);
  for (fem::Index i : rc.loaded_nodes)
    rc.ccx.prescribed_displacements[rc.scene.mesh.node_tags[i]] = displacement;
  return rc;
}

}  // namespace softgrasp::validation::test
