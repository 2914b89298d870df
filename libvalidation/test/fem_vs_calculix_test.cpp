// softgrasp's static solver against an independent FEM code, CalculiX 2.20
// (C3D4), on the same meshes, supports and loads.
// Linear: within 1e-4 of the largest displacement. Neo-Hookean under large
// deformation against ccx NLGEOM *HYPERELASTIC, NEO HOOKE: within 1e-3.
// The .frd keeps 6 significant digits, so ~1e-5 is the comparison's floor.

#include <gtest/gtest.h>

#include "calculix_reference.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/validation/calculix.hpp"

namespace softgrasp::validation {
namespace {

struct Comparison {
  double relative_difference = 0.0;
  double max_displacement = 0.0;
};

Comparison compare_with_calculix(const test::ReferenceCase& rc, int load_steps) {
  const CalculixSolution ref =
      solve_with_calculix(test::calculix_job_dir(rc.name), "job", rc.scene.mesh, rc.ccx);
  fem::Loads loads;
  for (const auto& [tag, f] : rc.ccx.nodal_forces)
    loads.forces.push_back({*rc.scene.mesh.node_index(tag), f});
  for (const auto& [tag, u] : rc.ccx.prescribed_displacements) {
    loads.displacements.push_back({*rc.scene.mesh.node_index(tag), u});
  }
  fem::StaticSettings settings;
  settings.load_steps = load_steps;
  const fem::StaticResult ours =
      fem::solve_static(rc.scene.mesh, rc.ccx.material, rc.ccx.fixed_nodes, loads, settings);
  EXPECT_TRUE(ours.converged()) << rc.name << ": " << ours.message;
  Comparison c;
  c.relative_difference = relative_max_difference(ours.displacement, ref.displacement);
  c.max_displacement = ref.displacement.colwise().norm().maxCoeff();
  std::printf("[ calculix ] %-22s max |u| %.4e m, max difference / max |u| = %.3e\n", rc.name.c_str(),
              c.max_displacement, c.relative_difference);
  return c;
}

TEST(FemVsCalculix, PaperSection51LiverLinear100N) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const Comparison c = compare_with_calculix(test::paper_s51_case(), 1);
  EXPECT_GT(c.max_displacement, 0.0);
  EXPECT_LT(c.relative_difference, 1e-4);
}

TEST(FemVsCalculix, BeamLinearTipLoad) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const Comparison c = compare_with_calculix(
      test::beam_tip_load_case(fem::MaterialModel::kLinear, Eigen::Vector3d(0, -1e-3, 0)), 1);
  EXPECT_LT(c.relative_difference, 1e-4);
}

TEST(FemVsCalculix, BeamNeoHookeanLargeDeflection) {
  SOFTGRASP_REQUIRE_CALCULIX();
  // 5 mN at the tip: 20 mm (0.2 L) by linear theory, twice the beam's
  // thickness, so the geometric nonlinearity matters.
  const auto rc = test::beam_tip_load_case(fem::MaterialModel::kNeoHookean, Eigen::Vector3d(0, -5e-3, 0));
  const Comparison c = compare_with_calculix(rc, 10);
  EXPECT_GT(c.max_displacement, 0.01);
  EXPECT_LT(c.relative_difference, 1e-3);
}

TEST(FemVsCalculix, LiverNeoHookeanPull) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const Comparison c = compare_with_calculix(test::liver_pull_case(), 10);
  EXPECT_GT(c.max_displacement, 0.02);
  EXPECT_LT(c.relative_difference, 1e-3);
}

TEST(FemVsCalculix, LiverNeoHookeanPrescribedLift) {
  SOFTGRASP_REQUIRE_CALCULIX();
  const Comparison c = compare_with_calculix(test::liver_lift_case(), 10);
  EXPECT_GT(c.max_displacement, 0.025);
  EXPECT_LT(c.relative_difference, 1e-3);
}

TEST(FemVsCalculix, LiverLinear) {
  SOFTGRASP_REQUIRE_CALCULIX();
  auto rc = test::liver_pull_case(Eigen::Vector3d(0, 0, 0.3));
  rc.name = "liver_linear";
  rc.ccx.material.model = fem::MaterialModel::kLinear;
  rc.ccx.step.nonlinear = false;
  const Comparison c = compare_with_calculix(rc, 1);
  EXPECT_LT(c.relative_difference, 1e-4);
}

}  // namespace
}  // namespace softgrasp::validation
