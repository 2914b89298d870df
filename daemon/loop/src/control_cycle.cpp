// ControlCycle: setup (the checks of the config and the nodes), the tick's
// orchestration over its pieces (cycle_impl.hpp) and the outputs. Commands,
// goals and plans: cycle_commands.cpp.

#include "softgrasp/loop/control_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "cycle_impl.hpp"
#include "cycle_math.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::loop {

using detail::to_eigen;
using detail::to_vec3;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw core::InputError("loop config: " + what);
}

void check_config(const CycleConfig& config) {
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
}

// The config first, then the nodes (each named by its mesh tag).
detail::CycleTopology checked_topology(const fem::Scene& scene, const CycleSetup& setup,
                                       const CycleConfig& config) {
  check_config(config);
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
  const auto tag = [&](fem::Index n) {
    return static_cast<std::uint32_t>(scene.mesh.node_tags[static_cast<std::size_t>(n)]);
  };
  detail::CycleTopology t;
  for (const fem::Index g : setup.grasp_nodes) {
    check_node(g, "grasp_nodes");
    require(std::find(scene.fixed_nodes.begin(), scene.fixed_nodes.end(), g) == scene.fixed_nodes.end(),
            "grasp_nodes: node tag " + std::to_string(tag(g)) + " is fixed (expected a free node)");
    t.grasps.push_back(fem::ConstraintPoint::at_node(g));
    t.grasp_ids.push_back(tag(g));
  }
  t.grasp_nodes = setup.grasp_nodes;
  for (const fem::Index f : feature_nodes) {
    check_node(f, "feature_nodes");
    t.features.push_back(fem::ConstraintPoint::at_node(f));
    t.feature_ids.push_back(tag(f));
  }
  std::vector<std::uint32_t> sorted = t.feature_ids;
  std::sort(sorted.begin(), sorted.end());
  const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
  require(twice == sorted.end(),
          "feature_nodes: node tag " + std::to_string(twice == sorted.end() ? 0 : *twice) + " listed twice");
  return t;
}

double step_bound(const config::SafetyLimits& s, double period_s) {
  const double speed_step = s.max_gripper_speed_m_s * period_s;
  return s.max_step_m > 0.0 ? std::min(s.max_step_m, speed_step) : speed_step;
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

ControlCycle::Impl::Impl(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& cfg)
    : config_(cfg),
      topology_(checked_topology(scene, setup, cfg)),
      num_arms_(static_cast<int>(topology_.grasps.size())),
      mesh_to_cell_m_(to_eigen(cfg.mesh_to_cell_m)),
      step_bound_m_(step_bound(cfg.safety, cfg.period_s)),
      gate_(cfg.safety, cfg.max_compliance_age_s, num_arms_),
      model_(scene, topology_.features, topology_.grasps, cfg.compliance == ComplianceMode::kAsynchronous,
             cfg.sync_every_ticks),
      features_(topology_.features, topology_.feature_ids, mesh_to_cell_m_),
      control_step_(static_cast<int>(topology_.features.size()), num_arms_,
                    detail::law_settings(cfg.damping, cfg.qp), detail::law_limits(cfg.safety, step_bound_m_)),
      approach_(
          std::min(std::min(cfg.control.approach_speed_m_s, cfg.safety.max_gripper_speed_m_s) * cfg.period_s,
                   step_bound_m_),
          cfg.approach_tolerance_m, cfg.grasp_timeout_s, topology_.grasp_ids),
      progress_(cfg.control.convergence_tolerance_m, cfg.control.stall_window_s,
                cfg.control.stall_min_decrease, cfg.period_s),
      commander_(num_arms_) {
  const Eigen::Index ng = 3 * static_cast<Eigen::Index>(num_arms_);
  grasp_ =
      control::GraspState{Eigen::VectorXd::Zero(ng), Eigen::VectorXd::Zero(ng), Eigen::VectorXd::Zero(ng)};
  grasp_points_ = Eigen::VectorXd::Zero(ng);
}

Eigen::Vector3d ControlCycle::Impl::grasp_point_cell(int a) const noexcept {
  return topology_.grasps[static_cast<std::size_t>(a)].position(model_.positions()) + mesh_to_cell_m_;
}

void ControlCycle::Impl::update_grasp_points() noexcept {
  for (int a = 0; a < num_arms_; ++a) grasp_points_.segment<3>(3 * a) = grasp_point_cell(a);
}

// ------------------------------------------------------------------- tick

void ControlCycle::Impl::step(const CycleInputs& in, CycleOutputs& out) noexcept {
  ++counters_.ticks;
  ++tick_;
  begin_outputs(out);
  if (model_.take_newest()) out.flags |= flags::kComplianceSwapped;
  read_observation(in, out);
  handle_goal(in, out);
  handle_plan(in, out);
  if (modes_.mode() == Mode::kIdle && task_.goal_set && task_.plan_accepted) {
    (void)modes_.raise(Event::kTaskReady, in.now_ns, out, "goal %llu and plan %llu ready",
                       static_cast<unsigned long long>(task_.goal_request_id),
                       static_cast<unsigned long long>(task_.plan_request_id));
  }
  handle_command(in, out);
  gate_.check_faults(in, modes_, out);
  switch (modes_.mode()) {
    case Mode::kApproaching:
      approach_tick(in, out);
      break;
    case Mode::kManipulating:
      manipulate_tick(in, out);
      break;
    default:
      break;  // hold
  }
  counters_.commands_sent += commander_.write(in.now_ns, grasp_.position, out);
  fill_state(in, out);
  count(out.flags);
}

void ControlCycle::Impl::begin_outputs(CycleOutputs& out) noexcept {
  out.command_count = 0;
  out.transition_count = 0;
  out.has_reply = false;
  out.reply = messages::CommandReply{};
  out.flags = 0;
  commander_.hold();
}

void ControlCycle::Impl::read_observation(const CycleInputs& in, CycleOutputs& out) noexcept {
  gate_.read(in);
  if (!gate_.observation_ok() || !features_.take_frame(*in.observation, model_.positions())) return;
  out.flags |= flags::kNewFrame;
  if (task_.goal_set) features_.update_measured_error();
}

void ControlCycle::Impl::approach_tick(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (gate_.hold(in, model_.snapshot(), model_.snapshot_current(), modes_, out)) {
    commander_.hold();
    return;
  }
  switch (approach_.tick(in, grasp_.position, modes_, out)) {
    case detail::Approach::Outcome::kMoving:
      commander_.move(ipc::GripperAction::kOpen);
      break;
    case detail::Approach::Outcome::kClosing:
      commander_.move(ipc::GripperAction::kClose);
      break;
    case detail::Approach::Outcome::kGrasped: {
      grasp_.close_grasp();
      const double rms = features_.measured_rms();
      progress_.restart(rms >= 0.0 ? rms : std::numeric_limits<double>::infinity());
      commander_.hold();
      break;
    }
    case detail::Approach::Outcome::kFault:
      commander_.hold();
      break;
  }
}

void ControlCycle::Impl::manipulate_tick(const CycleInputs& in, CycleOutputs& out) noexcept {
  bool updated = false;
  const fem::StepStatus st = model_.refresh(in.now_ns, tick_, updated);
  if (updated) out.flags |= flags::kComplianceUpdated;
  if (st != fem::StepStatus::kOk) {
    const std::string_view what = fem::to_string(st);
    (void)modes_.raise(Event::kFault, in.now_ns, out, "model update failed: %.*s",
                       static_cast<int>(what.size()), what.data());
    return;
  }
  if (gate_.hold(in, model_.snapshot(), model_.snapshot_current(), modes_, out)) {
    commander_.hold();
    return;
  }
  progress_.tick((out.flags & flags::kNewFrame) != 0, features_.measured_rms(), in.now_ns, modes_, out);
  if (modes_.mode() != Mode::kManipulating) return;  // converged or stalled: hold
  if (control_step_.run(features_, model_, grasp_, in.now_ns, tick_, modes_, out)) {
    commander_.move(ipc::GripperAction::kKeep);
  } else {
    ++counters_.qp_failures;
    commander_.hold();
  }
}

void ControlCycle::Impl::reset_model(std::int64_t now_ns) noexcept {
  grasp_.close_grasp();
  control_step_.reset();
  features_.forget_measurements();
  model_.reset(now_ns, tick_);
}

void ControlCycle::Impl::fill_state(const CycleInputs& in, CycleOutputs& out) noexcept {
  messages::TissueState& st = out.state;
  st.time_ns = in.now_ns;
  st.step = tick_;
  st.mode = modes_.mode();
  features_.fill(st, model_.positions());
  st.chamfer_m = 0.0;
  st.arm_count = static_cast<std::uint32_t>(num_arms_);
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    st.grasp_nodes[k] = task_.plan_accepted ? topology_.grasp_ids[k] : messages::kNoGraspNode;
    st.last_command_m[k] = to_vec3(grasp_.position.segment<3>(3 * a));
  }
  // The snapshot made at rest has no configuration time: -1 says "at rest"
  // (now − 0 would be the time since boot).
  const ComplianceSnapshot& snap = model_.snapshot();
  st.compliance_age_s =
      snap.config_time_ns > 0 ? 1e-9 * static_cast<double>(in.now_ns - snap.config_time_ns) : -1.0;
}

void ControlCycle::Impl::count(std::uint32_t f) noexcept {
  counters_.step_limited += (f & flags::kStepLimited) != 0;
  counters_.displacement_limited += (f & flags::kDisplacementLimited) != 0;
  counters_.workspace_limited += (f & flags::kWorkspaceLimited) != 0;
  counters_.force_limited += (f & flags::kForceLimited) != 0;
  counters_.hold_observation += (f & flags::kHoldObservation) != 0;
  counters_.hold_compliance += (f & flags::kHoldCompliance) != 0;
  counters_.compliance_swaps += (f & flags::kComplianceSwapped) != 0;
  counters_.compliance_updates += (f & flags::kComplianceUpdated) != 0;
}

// ------------------------------------------------------------- the facade

ControlCycle::ControlCycle(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& config)
    : impl_(std::make_unique<Impl>(scene, setup, config)) {}

ControlCycle::~ControlCycle() = default;

void ControlCycle::step(const CycleInputs& in, CycleOutputs& out) noexcept { impl_->step(in, out); }

Mode ControlCycle::mode() const noexcept { return impl_->modes_.mode(); }
const CycleCounters& ControlCycle::counters() const noexcept { return impl_->counters_; }
const CycleConfig& ControlCycle::config() const noexcept { return impl_->config_; }
int ControlCycle::num_features() const noexcept { return impl_->features_.size(); }
int ControlCycle::num_arms() const noexcept { return impl_->num_arms_; }
std::span<const std::uint32_t> ControlCycle::feature_ids() const noexcept { return impl_->features_.ids(); }
std::span<const std::uint32_t> ControlCycle::grasp_ids() const noexcept { return impl_->topology_.grasp_ids; }
std::span<const fem::Index> ControlCycle::grasp_nodes() const noexcept {
  return impl_->topology_.grasp_nodes;
}
Eigen::Vector3d ControlCycle::grasp_point_cell(int a) const noexcept { return impl_->grasp_point_cell(a); }
const Eigen::Matrix3Xd& ControlCycle::model_positions() const noexcept { return impl_->model_.positions(); }
Eigen::Vector3d ControlCycle::predicted_grasp_force(int a) const noexcept {
  return impl_->grasp_.grasp_force.segment<3>(3 * a);
}
double ControlCycle::measured_rms_error() const noexcept { return impl_->features_.measured_rms(); }
std::uint64_t ControlCycle::snapshot_serial() const noexcept { return impl_->model_.snapshot().serial; }

ComplianceLink ControlCycle::compliance_link() {
  return impl_->model_.link(impl_->topology_.features, impl_->topology_.grasps);
}

}  // namespace softgrasp::loop
