// ControlCycle: setup, the tick's skeleton, the observation and the
// outputs. Commands/goals/plans: cycle_commands.cpp; safety checks and
// holds: cycle_safety.cpp; the approach: cycle_approach.cpp; the
// manipulation step (QP, limits, eq. 9): control_law.cpp.

#include "softgrasp/loop/control_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <string>

#include "cycle_math.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/loop/bounded_text.hpp"

namespace softgrasp::loop {

using detail::to_eigen;
using detail::to_vec3;
using messages::CommandKind;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw core::InputError("loop config: " + what);
}

}  // namespace

const char* to_string(InputStatus status) noexcept {
  switch (status) {
    case InputStatus::kFresh:
      return "fresh";
    case InputStatus::kStale:
      return "stale";
    case InputStatus::kAbsent:
      return "absent";
  }
  return "?";
}

// ------------------------------------------------------------------ setup

CycleConfig cycle_config_from(const config::CellConfig& cell) {
  require(std::isfinite(cell.loop_rate_hz) && cell.loop_rate_hz > 0.0,
          cell.source_file + ": loop_rate_hz: expected a rate > 0 Hz");
  CycleConfig c;
  c.period_s = 1.0 / cell.loop_rate_hz;
  c.safety = cell.safety;
  c.control = cell.control;
  c.compliance = ComplianceMode::kAsynchronous;
  c.mesh_to_cell_m = {cell.mesh_origin_in_cell_m[0], cell.mesh_origin_in_cell_m[1],
                      cell.mesh_origin_in_cell_m[2]};
  return c;
}

ControlCycle::ControlCycle(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& config)
    : config_(config) {
  const auto& s = config.safety;
  const auto& c = config.control;
  require(std::isfinite(config.period_s) && config.period_s > 0.0, "period_s: expected a period > 0 s");
  require(config.sync_every_ticks >= 1, "sync_every_ticks: expected >= 1");
  require(s.max_gripper_speed_m_s > 0.0, "safety.max_gripper_speed_m_s: expected > 0 m/s");
  require(s.max_step_m >= 0.0, "safety.max_step_m: expected >= 0 m (0: speed x period)");
  require(s.max_displacement_m > 0.0, "safety.max_displacement_m: expected > 0 m");
  require(s.max_grasp_force_n > 0.0, "safety.max_grasp_force_n: expected > 0 N");
  require(s.observation_timeout_s > 0.0, "safety.observation_timeout_s: expected > 0 s");
  require(s.arm_state_timeout_s > 0.0, "safety.arm_state_timeout_s: expected > 0 s");
  for (int d = 0; d < 3; ++d) {
    require(s.workspace_min_m[d] < s.workspace_max_m[d],
            "safety.workspace: expected min < max on every axis");
  }
  require(c.convergence_tolerance_m > 0.0, "control.convergence_tolerance_m: expected > 0 m");
  require(c.stall_window_s > 0.0, "control.stall_window_s: expected > 0 s");
  require(c.stall_min_decrease >= 0.0, "control.stall_min_decrease: expected >= 0");
  require(c.approach_speed_m_s > 0.0, "control.approach_speed_m_s: expected > 0 m/s");
  require(config.max_compliance_age_s > 0.0, "max_compliance_age_s: expected > 0 s");
  require(config.approach_tolerance_m > 0.0, "approach_tolerance_m: expected > 0 m");
  require(config.grasp_timeout_s > 0.0, "grasp_timeout_s: expected > 0 s");
  require(config.damping >= 0.0, "damping: expected >= 0");
  require(!setup.grasp_nodes.empty() && setup.grasp_nodes.size() <= kMaxArms,
          "grasp_nodes: expected 1 or 2 grasp nodes (one per arm)");
  const std::vector<fem::Index>& feature_nodes =
      setup.feature_nodes.empty() ? scene.feature_nodes : setup.feature_nodes;
  require(!feature_nodes.empty() && feature_nodes.size() <= messages::kMaxFeatures,
          "feature_nodes: expected 1.." + std::to_string(messages::kMaxFeatures) + " feature nodes");
  const auto check_node = [&](fem::Index n, const char* what) {
    require(n >= 0 && n < scene.mesh.num_nodes(), std::string(what) + ": node index " + std::to_string(n) +
                                                      " out of range (mesh has " +
                                                      std::to_string(scene.mesh.num_nodes()) + " nodes)");
  };
  for (const fem::Index g : setup.grasp_nodes) {
    check_node(g, "grasp_nodes");
    require(std::find(scene.fixed_nodes.begin(), scene.fixed_nodes.end(), g) == scene.fixed_nodes.end(),
            "grasp_nodes: node tag " + std::to_string(scene.mesh.node_tags[static_cast<std::size_t>(g)]) +
                " is fixed (expected a free node)");
    grasps_.push_back(fem::ConstraintPoint::at_node(g));
    grasp_ids_.push_back(static_cast<std::uint32_t>(scene.mesh.node_tags[static_cast<std::size_t>(g)]));
  }
  grasp_nodes_ = setup.grasp_nodes;
  num_arms_ = static_cast<int>(grasps_.size());
  for (std::size_t i = 0; i < feature_nodes.size(); ++i) {
    check_node(feature_nodes[i], "feature_nodes");
    features_.push_back(fem::ConstraintPoint::at_node(feature_nodes[i]));
    const auto id =
        static_cast<std::uint32_t>(scene.mesh.node_tags[static_cast<std::size_t>(feature_nodes[i])]);
    feature_ids_.push_back(id);
    id_to_feature_.emplace_back(id, static_cast<int>(i));
  }
  std::sort(id_to_feature_.begin(), id_to_feature_.end());
  for (std::size_t i = 1; i < id_to_feature_.size(); ++i) {
    require(id_to_feature_[i].first != id_to_feature_[i - 1].first,
            "feature_nodes: node tag " + std::to_string(id_to_feature_[i].first) + " listed twice");
  }

  const double speed_step = s.max_gripper_speed_m_s * config.period_s;
  step_bound_m_ = s.max_step_m > 0.0 ? std::min(s.max_step_m, speed_step) : speed_step;

  model_ = std::make_unique<fem::Model>(scene.mesh, scene.material, scene.fixed_nodes);
  engine_ = std::make_unique<ComplianceEngine>(*model_, features_, grasps_);
  engine_->size(sync_snapshot_);
  engine_->size(sync_config_);
  const fem::StepStatus st = engine_->compute(sync_config_, sync_snapshot_);
  require(st == fem::StepStatus::kOk,
          "the controller's model at rest: compliance failed: " + std::string(fem::to_string(st)));
  configurations_ =
      std::make_unique<ConfigurationExchange>([this](ModelConfiguration& m) { engine_->size(m); });
  snapshots_ = std::make_unique<SnapshotExchange>([this](ComplianceSnapshot& m) { m = sync_snapshot_; });
  snapshot_ = config.compliance == ComplianceMode::kAsynchronous ? &snapshots_->front() : &sync_snapshot_;

  positions_ = model_->mesh().nodes;
  const Eigen::Index nf = 3 * static_cast<Eigen::Index>(features_.size());
  dx_ = Eigen::VectorXd::Zero(model_->num_dofs());
  control::Settings law_settings;  // every limit of the cell on
  law_settings.damping = config.damping;
  law_settings.qp = config.qp;
  control::Limits limits;
  limits.step_m = step_bound_m_;
  limits.displacement_m = s.max_displacement_m;
  for (std::size_t d = 0; d < 3; ++d) {
    limits.workspace_min_m[d] = s.workspace_min_m[d];
    limits.workspace_max_m[d] = s.workspace_max_m[d];
  }
  limits.grasp_force_n = s.max_grasp_force_n;
  law_ = std::make_unique<control::ControlLaw>(
      control::Dimensions{static_cast<int>(features_.size()), num_arms_}, law_settings, limits);
  grasp_ = law_->make_state();
  error_ = Eigen::VectorXd::Zero(nf);
  target_ = Eigen::VectorXd::Zero(nf);
  measured_ = Eigen::VectorXd::Zero(nf);
  model_at_measurement_ = Eigen::VectorXd::Zero(nf);
  measured_valid_.assign(features_.size(), 0);
  for (auto& o : orientation_) o = ipc::Quaternion{};
}

ControlCycle::~ControlCycle() = default;

ComplianceLink ControlCycle::compliance_link() {
  return ComplianceLink{model_.get(), features_, grasps_, configurations_.get(), snapshots_.get()};
}

Eigen::Vector3d ControlCycle::grasp_point_cell(int a) const noexcept {
  return grasps_[static_cast<std::size_t>(a)].position(positions_) + to_eigen(config_.mesh_to_cell_m);
}

Eigen::Vector3d ControlCycle::predicted_grasp_force(int a) const noexcept {
  return grasp_.grasp_force.segment<3>(3 * a);
}

void ControlCycle::reset_model_(std::int64_t now_ns) noexcept {
  positions_ = model_->mesh().nodes;
  grasp_.close_grasp();
  law_->reset();
  std::fill(measured_valid_.begin(), measured_valid_.end(), std::uint8_t{0});
  if (config_.compliance == ComplianceMode::kSynchronous) {
    sync_config_.positions = positions_;
    sync_config_.time_ns = now_ns;
    sync_config_.tick = step_;
    (void)engine_->compute(sync_config_, sync_snapshot_);
    ticks_since_update_ = 0;
  } else {
    ModelConfiguration& c = configurations_->back();
    c.positions = positions_;
    c.time_ns = now_ns;
    c.tick = step_;
    configurations_->publish();
    last_published_config_tick_ = step_;
  }
}

// ------------------------------------------------------------------- tick

void ControlCycle::step(const CycleInputs& in, CycleOutputs& out) noexcept {
  ++counters_.ticks;
  ++step_;
  begin_outputs_(in, out);
  if (config_.compliance == ComplianceMode::kAsynchronous && snapshots_->update()) {
    snapshot_ = &snapshots_->front();
    out.flags |= flags::kComplianceSwapped;
  }
  read_observation_(in, out);
  handle_goal_(in, out);
  handle_plan_(in, out);
  if (mode_ == Mode::kIdle && goal_set_ && plan_accepted_) {
    (void)transition_(Event::kTaskReady, in.now_ns, out, "goal %llu and plan %llu ready",
                      static_cast<unsigned long long>(goal_request_id_),
                      static_cast<unsigned long long>(plan_request_id_));
  }
  handle_command_(in, out);
  check_faults_(in, out);
  switch (mode_) {
    case Mode::kApproaching:
      approach_tick_(in, out);
      break;
    case Mode::kManipulating:
      manipulate_tick_(in, out);
      break;
    default:
      break;  // hold
  }
  write_commands_(in, out);
  fill_state_(in, out);

  const std::uint32_t f = out.flags;
  counters_.step_limited += (f & flags::kStepLimited) != 0;
  counters_.displacement_limited += (f & flags::kDisplacementLimited) != 0;
  counters_.workspace_limited += (f & flags::kWorkspaceLimited) != 0;
  counters_.force_limited += (f & flags::kForceLimited) != 0;
  counters_.hold_observation += (f & flags::kHoldObservation) != 0;
  counters_.hold_compliance += (f & flags::kHoldCompliance) != 0;
  counters_.compliance_swaps += (f & flags::kComplianceSwapped) != 0;
  counters_.compliance_updates += (f & flags::kComplianceUpdated) != 0;
}

void ControlCycle::begin_outputs_(const CycleInputs&, CycleOutputs& out) noexcept {
  out.command_count = 0;
  out.transition_count = 0;
  out.has_reply = false;
  out.reply = messages::CommandReply{};
  out.flags = 0;
  arm_command_ = ArmCommand::kHold;
  gripper_action_ = ipc::GripperAction::kKeep;
}

bool ControlCycle::transition_(Event event, std::int64_t now_ns, CycleOutputs& out, const char* format,
                               ...) noexcept {
  const std::optional<Mode> next = next_mode(mode_, event, paused_from_);
  if (!next) return false;
  if (out.transition_count < kMaxTransitionsPerTick) {
    messages::ModeTransition& t = out.transitions[out.transition_count++];
    t.time_ns = now_ns;
    t.from = mode_;
    t.to = *next;
    va_list args;
    va_start(args, format);
    std::vsnprintf(t.reason.chars.data(), t.reason.chars.size(), format, args);
    va_end(args);
  }
  if (event == Event::kPause) paused_from_ = mode_;
  mode_ = *next;
  holding_observation_ = holding_compliance_ = false;
  return true;
}

void ControlCycle::note_(std::int64_t now_ns, CycleOutputs& out, const char* format, ...) noexcept {
  if (out.transition_count >= kMaxTransitionsPerTick) return;
  messages::ModeTransition& t = out.transitions[out.transition_count++];
  t.time_ns = now_ns;
  t.from = mode_;
  t.to = mode_;
  va_list args;
  va_start(args, format);
  std::vsnprintf(t.reason.chars.data(), t.reason.chars.size(), format, args);
  va_end(args);
}

// ----------------------------------------------------------------- inputs

void ControlCycle::read_observation_(const CycleInputs& in, CycleOutputs& out) noexcept {
  const ipc::KeyPointObservation* obs = in.observation;
  observation_ok_ = false;
  if (obs == nullptr || in.observation_status != InputStatus::kFresh) return;
  const double age_s = 1e-9 * static_cast<double>(in.now_ns - obs->capture_time_ns);
  observation_ok_ = age_s <= config_.safety.observation_timeout_s;
  if (!observation_ok_ || (have_frame_ && obs->frame_id == last_frame_id_)) return;
  have_frame_ = true;
  last_frame_id_ = obs->frame_id;
  out.flags |= flags::kNewFrame;
  const Eigen::Vector3d offset = to_eigen(config_.mesh_to_cell_m);
  const std::uint32_t count = std::min(obs->count, ipc::KeyPointObservation::kMaxKeyPoints);
  for (std::uint32_t k = 0; k < count; ++k) {
    const ipc::KeyPoint& kp = obs->key_points[k];
    if (kp.valid == 0) continue;
    const auto it = std::lower_bound(id_to_feature_.begin(), id_to_feature_.end(), std::make_pair(kp.id, -1));
    if (it == id_to_feature_.end() || it->first != kp.id) continue;
    const int i = it->second;
    measured_.segment<3>(3 * i) = to_eigen(kp.position_m) - offset;
    model_at_measurement_.segment<3>(3 * i) = features_[static_cast<std::size_t>(i)].position(positions_);
    measured_valid_[static_cast<std::size_t>(i)] = 1;
  }
  if (!goal_set_) return;
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < features_.size(); ++i) {
    if (measured_valid_[i] == 0) continue;
    const auto k = static_cast<Eigen::Index>(3 * i);
    sum += (measured_.segment<3>(k) - target_.segment<3>(k)).squaredNorm();
    ++n;
  }
  if (n > 0) measured_rms_ = std::sqrt(sum / n);
}

// ---------------------------------------------------------------- outputs

void ControlCycle::write_commands_(const CycleInputs& in, CycleOutputs& out) noexcept {
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    ipc::GripperCommand& c = out.commands[k];
    c = ipc::GripperCommand{};
    c.time_ns = in.now_ns;
    c.sequence = ++command_sequence_;
    c.reference = ipc::PoseReference::kAbsolute;
    c.gripper = gripper_action_;
    if (quick_stop_pending_) {
      c.mode = ipc::CommandMode::kQuickStop;
      c.gripper = ipc::GripperAction::kKeep;
    } else if (arm_command_ == ArmCommand::kMove) {
      c.mode = ipc::CommandMode::kMove;
      c.position_m = to_vec3(setpoint_[k]);
      c.orientation = orientation_[k];
    } else {
      c.mode = ipc::CommandMode::kHold;
    }
  }
  quick_stop_pending_ = false;
  out.command_count = static_cast<std::uint32_t>(num_arms_);
  counters_.commands_sent += static_cast<std::uint64_t>(num_arms_);
}

void ControlCycle::fill_state_(const CycleInputs& in, CycleOutputs& out) noexcept {
  messages::TissueState& st = out.state;
  st.time_ns = in.now_ns;
  st.step = step_;
  st.mode = mode_;
  st.feature_count = static_cast<std::uint32_t>(features_.size());
  const Eigen::Vector3d offset = to_eigen(config_.mesh_to_cell_m);
  for (std::size_t i = 0; i < features_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    const Eigen::Vector3d p = measured_valid_[i] != 0 ? Eigen::Vector3d(measured_.segment<3>(k))
                                                      : features_[i].position(positions_);
    st.feature_positions_m[i] = to_vec3(p + offset);
    st.feature_targets_m[i] = to_vec3(Eigen::Vector3d(target_.segment<3>(k)) + offset);
  }
  st.feature_error_m = measured_rms_ >= 0.0 ? measured_rms_ : 0.0;
  st.shape_error_m2 = st.feature_error_m * st.feature_error_m;  // e_s = e_f / n_f (eq. 15)
  st.chamfer_m = 0.0;
  st.arm_count = static_cast<std::uint32_t>(num_arms_);
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    st.grasp_nodes[k] = grasp_ids_[k];
    st.last_command_m[k] = to_vec3(setpoint_[k]);
  }
  // The snapshot made at rest has no configuration time: -1 says "at rest"
  // (now − 0 would be the time since boot).
  st.compliance_age_s = snapshot_->config_time_ns > 0
                            ? 1e-9 * static_cast<double>(in.now_ns - snapshot_->config_time_ns)
                            : -1.0;
}

}  // namespace softgrasp::loop
