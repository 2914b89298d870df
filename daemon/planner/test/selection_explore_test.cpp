// Temporary exploration (removed before hand-off).
#include <gtest/gtest.h>
#include <fmt/core.h>
#include "planner/closed_loop.hpp"
#include "planner/grasp_selection.hpp"
#include "selection_test_support.hpp"

namespace softgrasp::planner {
namespace {
TEST(DISABLED_Explore, Candidates) {
  const fem::Scene& scene = test::selection_liver();
  fmt::print("edge {:.4f}\n", fem::Model(scene.mesh, scene.material, scene.fixed_nodes).edge_length());
  for (int c = 0; c < 20; ++c) {
    const auto t = test::forced_target({{c, Eigen::Vector3d(0.3, -0.2, 1.5)}});
    const fem::Index n = scene.candidate_nodes[c];
    const double u = (t.deformed.col(n) - scene.mesh.nodes.col(n)).norm();
    const GraspPlan p = plan_grasps(scene, t.target, {});
    SelectionOptions d; d.method = GraspMethod::kDistance;
    const GraspPlan pd = plan_grasps(scene, t.target, d);
    SelectionOptions pp; pp.method = GraspMethod::kPaper;
    const GraspPlan ppp = plan_grasps(scene, t.target, pp);
    fmt::print("c {:2} tag {:4} x ({:+.3f},{:+.3f},{:+.3f}) u {:.4f} e0 {:.3e} exact {} pe {:.2e} paper {} dist {} lam {:.2f} {:.2f} {:.2f}\n", c,
               scene.mesh.node_tags[n], scene.mesh.nodes(0, n), scene.mesh.nodes(1, n), scene.mesh.nodes(2, n), u,
               p.initial_error, p.chosen.candidates[0], p.chosen.predicted_error, ppp.chosen.candidates[0], pd.chosen.candidates[0],
               p.delta_lambda[0], p.delta_lambda[1], p.delta_lambda[2]);
  }
}
}  // namespace
}  // namespace softgrasp::planner
#include "softgrasp_test/alloc_counter.hpp"
#include "libfem/compliance.hpp"
#include "libfem/fem_step.hpp"
#include "libqp/active_set_solver.hpp"
namespace softgrasp::planner {
namespace {
TEST(DISABLED_Explore, Alloc) {
  const fem::Scene& scene = test::selection_liver();
  const auto t = test::forced_target({{4, Eigen::Vector3d(0.3, -0.2, 1.5)}});
  const fem::Model model(scene.mesh, scene.material, scene.fixed_nodes);
  fem::Workspace ws(model);
  fem::Compliance c(model, ws, t.target.constraint_points(), {fem::ConstraintPoint::at_node(scene.candidate_nodes[4]), fem::ConstraintPoint::at_node(scene.candidate_nodes[11])});
  ASSERT_EQ(fem::control_step(model, ws, c), fem::StepStatus::kOk);
  ASSERT_EQ(fem::control_step(model, ws, c), fem::StepStatus::kOk);
  {
    softgrasp_test::AllocationCounter counter;
    ASSERT_EQ(fem::control_step(model, ws, c), fem::StepStatus::kOk);
    fmt::print("control_step allocs {}\n", counter.allocations());
  }
  Eigen::MatrixXd q(6, 6);
  {
    softgrasp_test::AllocationCounter counter;
    q.noalias() = c.jacobian().middleRows(0, 48).transpose() * c.jacobian().middleRows(0, 48);
    fmt::print("gemm allocs {}\n", counter.allocations());
  }
  qp::ActiveSetSolver s(qp::QpDimensions{6, 0, 0});
  q.diagonal().array() += 1.0;
  Eigen::VectorXd cc = Eigen::VectorXd::Ones(6), l = Eigen::VectorXd::Constant(6, -0.1), u = -l;
  s.update_q(q); s.update_c(cc); s.update_bounds(l, u); (void)s.solve();
  {
    softgrasp_test::AllocationCounter counter;
    s.update_q(q); s.update_c(cc); s.update_bounds(l, u); (void)s.solve();
    fmt::print("qp allocs {}\n", counter.allocations());
  }
  Eigen::VectorXd dd = Eigen::VectorXd::Constant(6, 1e-4);
  {
    softgrasp_test::AllocationCounter counter;
    ASSERT_EQ(c.apply_grasp_displacement(model, ws, dd), fem::StepStatus::kOk);
    fmt::print("apply allocs {}\n", counter.allocations());
  }
  {
    softgrasp_test::AllocationCounter counter;
    ASSERT_EQ(fem::control_step(model, ws, c), fem::StepStatus::kOk);
    fmt::print("control_step2 allocs {}\n", counter.allocations());
  }
}
}  // namespace
}  // namespace softgrasp::planner
namespace softgrasp::planner {
namespace {
TEST(DISABLED_Explore, Sweep) {
  const fem::Scene& scene = test::selection_liver();
  for (int forced : {0, 9, 18, 14, 7}) {
    const auto t = test::forced_target({{forced, Eigen::Vector3d(0.3, -0.2, 1.5)}});
    const GraspPlan p = plan_grasps(scene, t.target, {});
    SelectionOptions d; d.method = GraspMethod::kDistance;
    const GraspPlan pd = plan_grasps(scene, t.target, d);
    fmt::print("forced {} exact {} distance {} plan {:.3f} ms (compliance {:.3f} sel {:.3f} rank {:.3f}) setup {:.1f}\n", forced, p.chosen.candidates[0], pd.chosen.candidates[0],
               p.timing.planning_ms, p.timing.compliance_ms, p.timing.selection_ms, p.timing.ranking_ms, p.timing.setup_ms);
    std::vector<std::pair<double,int>> es;
    double total_ms = 0;
    for (int c = 0; c < 20; ++c) {
      ClosedLoopOptions o; o.max_steps = 60;
      const auto r = simulate_closed_loop(scene, t.target, std::vector<fem::Index>{scene.candidate_nodes[c]}, o);
      es.push_back({r.terminal_mean_error, c});
      total_ms += r.elapsed_ms;
      if (c == forced || c == pd.chosen.candidates[0]) fmt::print("   c {} e_s {:.3e} steps {} stop {} {:.0f} ms\n", c, r.terminal_mean_error, r.steps, to_string(r.stop), r.elapsed_ms);
    }
    std::sort(es.begin(), es.end());
    fmt::print("   oracle order:");
    for (int i = 0; i < 5; ++i) fmt::print(" {}:{:.2e}", es[i].second, es[i].first);
    fmt::print("  total {:.0f} ms\n", total_ms);
  }
}
}  // namespace
}  // namespace softgrasp::planner
