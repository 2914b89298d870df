// One control law for the daemon's cycle and the simulated closed loop
// (libcontrol): given the same J (the controller's model at rest, grasp at
// the same node), the same feature error and the same step and displacement
// limits, ControlCycle's first manipulating command and GraspController's
// step are the same doubles, bit for bit. The cycle's own limits (workspace
// box, norm and grasp-force scaling) are set wide so that they do not act.

#include <gtest/gtest.h>

#include "loop_test_support.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace softgrasp::loop {
namespace {

using messages::Mode;
using test::FakeCell;

TEST(ControlLawShared, CycleAndClosedLoopCommandTheSameStepBitForBit) {
  CycleConfig config = test::quick_config();
  config.safety.max_gripper_speed_m_s = 50.0;  // a 10 cm step bound per 2 ms tick
  config.safety.max_displacement_m = 0.05;     // m, per axis in both; the ball only in the cycle
  config.safety.max_grasp_force_n = 1e3;       // N
  FakeCell cell(config);
  const Eigen::Vector3d shift(0.0, 0.0, 0.004);  // m
  cell.to_manipulating(shift);
  ASSERT_EQ(cell.cycle.mode(), Mode::kManipulating);
  const Eigen::Vector3d grasp_point = FakeCell::to_eig(cell.out->state.last_command_m[0]);
  ASSERT_EQ(grasp_point, cell.cycle.grasp_point_cell(0));  // the model is at rest
  cell.tick();                                             // the first control step
  ASSERT_EQ(cell.cycle.mode(), Mode::kManipulating) << cell.last_reason();
  ASSERT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
  constexpr std::uint32_t kLimits =
      flags::kStepLimited | flags::kDisplacementLimited | flags::kWorkspaceLimited | flags::kForceLimited;
  EXPECT_EQ(cell.out->flags & kLimits, 0u);

  // The closed loop's controller on the same model, node and features.
  const fem::Scene& scene = cell.scene;
  std::vector<fem::ConstraintPoint> features;
  for (const fem::Index n : scene.feature_nodes) features.push_back(fem::ConstraintPoint::at_node(n));
  const Eigen::Index nf = 3 * static_cast<Eigen::Index>(features.size());
  Eigen::VectorXd observed(nf), target(nf);
  for (std::size_t i = 0; i < features.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    observed.segment<3>(k) = scene.mesh.nodes.col(scene.feature_nodes[i]);  // what the fake camera saw
    target.segment<3>(k) = FakeCell::to_eig(cell.goal->key_point_target_m[i]);
  }
  sim::ControllerSettings settings;
  settings.step_bound = config.safety.max_gripper_speed_m_s * config.period_s;  // the cycle's per-tick bound
  settings.max_travel = config.safety.max_displacement_m;
  settings.damping = config.damping;
  settings.qp = config.qp;
  sim::GraspController controller(
      scene.mesh, scene.material, scene.fixed_nodes, features,
      std::vector<fem::Index>(cell.cycle.grasp_nodes().begin(), cell.cycle.grasp_nodes().end()), settings);
  ASSERT_EQ(controller.step(observed, target), sim::ControlStatus::kOk);
  const Eigen::Vector3d step = controller.delta_grasp().segment<3>(0);
  ASSERT_GT(step.norm(), 1e-3);  // a real step, not a trivial zero

  const Eigen::Vector3d expected = grasp_point + step;
  const ipc::Vec3& commanded = cell.out->commands[0].position_m;
  EXPECT_EQ(commanded.x, expected.x());
  EXPECT_EQ(commanded.y, expected.y());
  EXPECT_EQ(commanded.z, expected.z());
}

}  // namespace
}  // namespace softgrasp::loop
