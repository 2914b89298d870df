#pragma once
// A fake cell for ControlCycle tests: the shipped liver scene, an arm that
// goes exactly where it is commanded (and grasps when it closes at the
// grasp point), a camera that reports the feature nodes of `world`
// positions, and helpers for commands, goals and plans. Time is a fake
// clock advanced by one period per tick.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/loop/control_cycle.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::loop::test {

inline const fem::Scene& liver() {
  static const fem::Scene scene =
      fem::load_scene(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/scenes/liver.yaml");
  return scene;
}

/// The candidate the closed-loop tests grasp (as the planner's tests).
inline constexpr int kGraspCandidate = 9;

/// Mode tests: no per-tick refactorisation (the rest snapshot serves).
inline CycleConfig quick_config() {
  CycleConfig c;
  c.period_s = 0.002;
  c.compliance = ComplianceMode::kSynchronous;
  c.sync_every_ticks = 1 << 30;
  c.max_compliance_age_s = 1e6;
  c.control.approach_speed_m_s = 0.05;
  c.safety.max_gripper_speed_m_s = 0.05;
  return c;
}

struct FakeCell {
  explicit FakeCell(const CycleConfig& config = quick_config(), int candidate = kGraspCandidate)
      : scene(liver()),
        cycle(scene, CycleSetup{{scene.candidate_nodes.at(static_cast<std::size_t>(candidate))}, {}}, config),
        world(scene.mesh.nodes),
        goal(std::make_unique<messages::Goal>()),
        plan(std::make_unique<messages::GraspPlan>()),
        out(std::make_unique<CycleOutputs>()) {
    period_ns = static_cast<std::int64_t>(config.period_s * 1e9);
    arm.gripper_position_m = to_vec(cycle.grasp_point_cell(0) + Eigen::Vector3d(0.0, 0.0, 0.004));
    arm.grasp_state = ipc::GraspState::kOpen;
    arm.driver_state = ipc::DriverState::kReady;
  }

  static ipc::Vec3 to_vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
  static Eigen::Vector3d to_eig(const ipc::Vec3& v) { return {v.x, v.y, v.z}; }

  /// Targets: the feature nodes' rest positions + `shift` (m).
  void send_goal(const Eigen::Vector3d& shift, std::uint32_t key_points = 0) {
    goal->request_id = ++request;
    goal->arm_count = 1;
    goal->key_point_count = key_points != 0 ? key_points : static_cast<std::uint32_t>(cycle.num_features());
    for (int i = 0; i < cycle.num_features(); ++i) {
      const fem::Index node = scene.feature_nodes[static_cast<std::size_t>(i)];
      goal->key_point_target_m[static_cast<std::size_t>(i)] = to_vec(scene.mesh.nodes.col(node) + shift);
    }
    goal_seq += 2;
  }
  void send_targets(const std::vector<Eigen::Vector3d>& targets) {
    goal->request_id = ++request;
    goal->arm_count = 1;
    goal->key_point_count = static_cast<std::uint32_t>(targets.size());
    for (std::size_t i = 0; i < targets.size(); ++i) goal->key_point_target_m[i] = to_vec(targets[i]);
    goal_seq += 2;
  }
  void send_plan(std::uint32_t node_tag = 0) {
    plan->request_id = ++request;
    plan->arm_count = 1;
    plan->chosen_nodes[0] = node_tag != 0 ? node_tag : cycle.grasp_ids()[0];
    plan_seq += 2;
  }
  void send(messages::CommandKind kind) {
    command.request_id = ++request;
    command.kind = kind;
    command_seq += 2;
  }

  /// One tick: camera and arm inputs at `now`, step, the arm follows.
  void tick() {
    now_ns += period_ns;
    if (camera_live) {
      obs.capture_time_ns = now_ns;
      obs.frame_id = ++frame;
      obs.count = static_cast<std::uint32_t>(cycle.num_features());
      for (int i = 0; i < cycle.num_features(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        obs.key_points[k].id = cycle.feature_ids()[k];
        obs.key_points[k].valid = 1;
        obs.key_points[k].position_m = to_vec(world.col(scene.feature_nodes[k]));
      }
    }
    if (arm_live) arm.time_ns = now_ns;
    in.now_ns = now_ns;
    in.observation = have_observation ? &obs : nullptr;
    in.observation_status = observation_status;
    in.arm[0] = have_arm ? &arm : nullptr;
    in.arm_status[0] = arm_status;
    in.command = &command;
    in.command_sequence = command_seq;
    in.goal = goal.get();
    in.goal_sequence = goal_seq;
    in.plan = plan.get();
    in.plan_sequence = plan_seq;
    in.consecutive_overruns = overruns;
    in.command_drops = command_drops;
    {
      softgrasp::test_support::AllocationCounter counter;  // step() only: the harness allocates
      cycle.step(in, *out);
      step_allocations += counter.allocations();
    }
    record();
    follow();
  }

  void record() {
    for (std::uint32_t t = 0; t < out->transition_count; ++t) transitions.push_back(out->transitions[t]);
    if (out->has_reply) replies.push_back(out->reply);
  }

  /// The arm goes where it is told; closing at the grasp point grasps.
  void follow() {
    if (!arm_follows || out->command_count == 0) return;
    const ipc::GripperCommand& c = out->commands[0];
    arm.last_command_sequence = c.sequence;
    if (c.mode == ipc::CommandMode::kMove) arm.gripper_position_m = c.position_m;
    if (c.gripper == ipc::GripperAction::kClose && arm.grasp_state != ipc::GraspState::kGrasped &&
        arm.grasp_state != ipc::GraspState::kClosedEmpty) {
      arm.grasp_state = close_result;
    }
    if (c.gripper == ipc::GripperAction::kOpen) arm.grasp_state = ipc::GraspState::kOpen;
  }

  /// Ticks until the mode is `m` (at most `max_ticks`); true if reached.
  bool run_until(messages::Mode m, int max_ticks) {
    for (int k = 0; k < max_ticks; ++k) {
      if (cycle.mode() == m) return true;
      tick();
    }
    return cycle.mode() == m;
  }

  /// idle → planned → approaching → manipulating with a goal `shift`.
  void to_manipulating(const Eigen::Vector3d& shift = Eigen::Vector3d(0.0, 0.0, 0.005)) {
    send_goal(shift);
    send_plan();
    tick();
    ASSERT_EQ(cycle.mode(), messages::Mode::kPlanned) << last_reason();
    send(messages::CommandKind::kStart);
    tick();
    ASSERT_EQ(cycle.mode(), messages::Mode::kApproaching) << last_reason();
    ASSERT_TRUE(run_until(messages::Mode::kManipulating, 2000)) << last_reason();
  }

  [[nodiscard]] std::string last_reason() const {
    if (!replies.empty() && !replies.back().accepted) return std::string(view(replies.back().reason));
    return transitions.empty() ? std::string("(no transition)")
                               : std::string(view(transitions.back().reason));
  }
  /// True if some recorded transition's reason contains `text`.
  [[nodiscard]] bool saw(const std::string& text) const {
    for (const auto& t : transitions) {
      if (std::string(view(t.reason)).find(text) != std::string::npos) return true;
    }
    return false;
  }

  const fem::Scene& scene;
  ControlCycle cycle;
  Eigen::Matrix3Xd world;  // what the camera sees (mesh = cell frame here)
  ipc::KeyPointObservation obs{};
  ipc::ArmState arm{};
  messages::Command command{};
  std::unique_ptr<messages::Goal> goal;
  std::unique_ptr<messages::GraspPlan> plan;
  std::unique_ptr<CycleOutputs> out;
  CycleInputs in{};
  std::int64_t now_ns = 1'000'000'000;
  std::int64_t period_ns = 2'000'000;
  std::uint64_t request = 0, command_seq = 0, goal_seq = 0, plan_seq = 0, frame = 0;
  bool camera_live = true, arm_live = true, arm_follows = true;
  bool have_observation = true, have_arm = true;
  InputStatus observation_status = InputStatus::kFresh;
  InputStatus arm_status = InputStatus::kFresh;
  std::uint32_t overruns = 0;
  std::uint64_t command_drops = 0;
  std::size_t step_allocations = 0;  // heap allocations inside step(), all ticks
  ipc::GraspState close_result = ipc::GraspState::kGrasped;
  std::vector<messages::ModeTransition> transitions;
  std::vector<messages::CommandReply> replies;
};

}  // namespace softgrasp::loop::test
