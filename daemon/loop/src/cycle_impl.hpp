#pragma once
// ControlCycle::Impl: the orchestration of a tick over the cycle's pieces,
// each with one job (docs/loop.md has a section per piece):
//   ModeMachine       the mode and every transition's reason
//   SafetyGate        input freshness, faults and holds (limits apart from the controller)
//   ControllerModel   the FEM state x, the compliance snapshot, eq. 9
//   FeatureEstimator  features between camera frames, the goal, the measured error
//   ControlStep       the control law (libcontrol) on the estimate, then eq. 9
//   Approach          bounded-speed approach, close, grasp confirmation or timeout
//   ProgressMonitor   converged / stalled, on measurements
//   GripperCommander  the command of every arm, every tick
// Impl itself routes the inputs (commands, goals, plans) to them and fills
// the outputs. Construction allocates and throws; step() does neither.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "approach.hpp"
#include "control_step.hpp"
#include "controller_model.hpp"
#include "feature_estimator.hpp"
#include "gripper_commander.hpp"
#include "progress_monitor.hpp"
#include "safety_gate.hpp"
#include "softgrasp/control/control_law.hpp"
#include "softgrasp/loop/control_cycle.hpp"
#include "softgrasp/loop/mode_machine.hpp"

namespace softgrasp::loop {

namespace detail {

/// The nodes of the cycle's model, checked against the scene (setup).
struct CycleTopology {
  std::vector<fem::Index> grasp_nodes;
  std::vector<fem::ConstraintPoint> grasps, features;
  std::vector<std::uint32_t> grasp_ids, feature_ids;  // mesh node tags
};

/// The goal, plan and command slots as the cycle last saw them, and the task
/// they make up.
struct TaskState {
  bool goal_set = false;
  bool plan_accepted = false;
  std::uint64_t goal_request_id = 0, plan_request_id = 0;
  std::uint64_t last_command_seq = 0, last_goal_seq = 0, last_plan_seq = 0;
};

}  // namespace detail

struct ControlCycle::Impl {
  Impl(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& config);

  void step(const CycleInputs& in, CycleOutputs& out) noexcept;

  // The tick's pieces (control_cycle.cpp).
  void begin_outputs(CycleOutputs& out) noexcept;
  void read_observation(const CycleInputs& in, CycleOutputs& out) noexcept;
  void approach_tick(const CycleInputs& in, CycleOutputs& out) noexcept;
  void manipulate_tick(const CycleInputs& in, CycleOutputs& out) noexcept;
  void fill_state(const CycleInputs& in, CycleOutputs& out) noexcept;
  void count(std::uint32_t f) noexcept;  // the counters of this tick's flags
  // Operator commands, goals, plans (cycle_commands.cpp).
  void handle_goal(const CycleInputs& in, CycleOutputs& out) noexcept;
  void handle_plan(const CycleInputs& in, CycleOutputs& out) noexcept;
  void handle_command(const CycleInputs& in, CycleOutputs& out) noexcept;
  void start_approach(const CycleInputs& in) noexcept;
  void reset_model(std::int64_t now_ns) noexcept;

  [[nodiscard]] Eigen::Vector3d grasp_point_cell(int a) const noexcept;
  /// Every arm's grasp point at the model's configuration, cell frame, into grasp_points_.
  void update_grasp_points() noexcept;

  CycleConfig config_;
  detail::CycleTopology topology_;
  int num_arms_;
  Eigen::Vector3d mesh_to_cell_m_;
  double step_bound_m_;  // per tick and arm [m]

  ModeMachine modes_;
  detail::SafetyGate gate_;
  detail::ControllerModel model_;
  detail::FeatureEstimator features_;
  detail::ControlStep control_step_;
  detail::Approach approach_;
  detail::ProgressMonitor progress_;
  detail::GripperCommander commander_;
  control::GraspState grasp_;     // setpoints (cell frame), travel and grasp force since closing
  Eigen::VectorXd grasp_points_;  // buffer: grasp points, cell frame, 3 per arm [m]
  detail::TaskState task_;
  std::uint64_t tick_ = 0;
  CycleCounters counters_;
};

}  // namespace softgrasp::loop
