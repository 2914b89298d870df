// ControlCycle: operator commands (a reply for each), goals, plans, and the
// checks and set-up of `start`.

#include <algorithm>
#include <cmath>
#include <limits>

#include "cycle_math.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {

using detail::grasp_state_name;
using detail::ms;
using detail::to_eigen;
using detail::to_vec3;
using messages::CommandKind;

void ControlCycle::handle_goal_(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.goal == nullptr || in.goal_sequence == 0 || in.goal_sequence == last_goal_seq_) return;
  last_goal_seq_ = in.goal_sequence;
  const messages::Goal& g = *in.goal;
  const auto id = static_cast<unsigned long long>(g.request_id);
  if (g.key_point_count != features_.size()) {
    note_(in.now_ns, out,
          "goal %llu rejected: %u key points, the loop's model has %zu features (scene order; convert other "
          "goals "
          "with the planner)",
          id, g.key_point_count, features_.size());
    return;
  }
  if (g.arm_count != static_cast<std::uint32_t>(num_arms_)) {
    note_(in.now_ns, out, "goal %llu rejected: %u arms, the loop's model has %d", id, g.arm_count, num_arms_);
    return;
  }
  if (mode_ == Mode::kFault) {
    note_(in.now_ns, out, "goal %llu rejected: in fault (reset first)", id);
    return;
  }
  const Eigen::Vector3d offset = to_eigen(config_.mesh_to_cell_m);
  for (std::size_t i = 0; i < features_.size(); ++i) {
    target_.segment<3>(static_cast<Eigen::Index>(3 * i)) = to_eigen(g.key_point_target_m[i]) - offset;
  }
  goal_set_ = true;
  goal_request_id_ = g.request_id;
  best_rms_ = window_start_best_ = std::numeric_limits<double>::infinity();
  window_elapsed_s_ = 0.0;
  measured_rms_ = -1.0;
  note_(in.now_ns, out, "goal %llu accepted (%zu features)", id, features_.size());
}

void ControlCycle::handle_plan_(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.plan == nullptr || in.plan_sequence == 0 || in.plan_sequence == last_plan_seq_) return;
  last_plan_seq_ = in.plan_sequence;
  const messages::GraspPlan& p = *in.plan;
  const auto id = static_cast<unsigned long long>(p.request_id);
  bool same = p.arm_count == static_cast<std::uint32_t>(num_arms_);
  for (int a = 0; same && a < num_arms_; ++a)
    same = p.chosen_nodes[static_cast<std::size_t>(a)] == grasp_ids_[static_cast<std::size_t>(a)];
  if (!same) {
    note_(in.now_ns, out,
          "plan %llu rejected: its grasp nodes differ from the loop's model (node %u): needs a new cycle", id,
          grasp_ids_[0]);
    return;
  }
  if (mode_ != Mode::kIdle && mode_ != Mode::kPlanned) {
    note_(in.now_ns, out, "plan %llu ignored in mode %s", id, to_string(mode_));
    return;
  }
  plan_accepted_ = true;
  plan_request_id_ = p.request_id;
}

void ControlCycle::handle_command_(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.command == nullptr || in.command_sequence == 0 || in.command_sequence == last_command_seq_) return;
  last_command_seq_ = in.command_sequence;
  const messages::Command& c = *in.command;
  const auto id = static_cast<unsigned long long>(c.request_id);
  out.has_reply = true;
  out.reply.request_id = c.request_id;
  messages::BoundedText& reason = out.reply.reason;
  const Mode before = mode_;
  const auto refuse = [&] {
    out.reply.accepted = false;
    set_text(reason, "%s: not allowed in mode %s", to_string(c.kind), to_string(before));
  };
  switch (c.kind) {
    case CommandKind::kPlan:
      if (mode_ != Mode::kIdle && mode_ != Mode::kPlanned) return refuse();
      if (!goal_set_) {
        out.reply.accepted = false;
        set_text(reason, "plan: no goal (send a goal first)");
        return;
      }
      out.flags |= flags::kPlanRequested;
      out.reply.accepted = true;
      set_text(reason, "planning requested for goal %llu", static_cast<unsigned long long>(goal_request_id_));
      return;
    case CommandKind::kStart: {
      if (mode_ != Mode::kPlanned) return refuse();
      messages::BoundedText why;
      if (!start_checks_(in, why)) {
        out.reply.accepted = false;
        set_text(reason, "start refused: %s", why.chars.data());
        return;
      }
      (void)transition_(Event::kStart, in.now_ns, out, "operator start (request %llu)", id);
      enter_approach_(in);
      break;
    }
    case CommandKind::kPause:
      if (!transition_(Event::kPause, in.now_ns, out, "operator pause (request %llu)", id)) return refuse();
      break;
    case CommandKind::kResume:
      if (!transition_(Event::kResume, in.now_ns, out, "operator resume (request %llu)", id)) return refuse();
      break;
    case CommandKind::kStop:
      if (!transition_(Event::kStop, in.now_ns, out, "operator stop (request %llu): holding, task dropped",
                       id)) {
        return refuse();
      }
      goal_set_ = plan_accepted_ = false;
      break;
    case CommandKind::kReset:
      if (!transition_(Event::kReset, in.now_ns, out, "operator reset (request %llu)", id)) return refuse();
      goal_set_ = plan_accepted_ = false;
      reset_model_(in.now_ns);
      break;
    case CommandKind::kAbort:
      if (!transition_(Event::kAbort, in.now_ns, out, "operator abort (request %llu): quick stop", id))
        return refuse();
      quick_stop_pending_ = true;
      break;
  }
  out.reply.accepted = true;
  set_text(reason, "%s: %s -> %s", to_string(c.kind), to_string(before), to_string(mode_));
}

bool ControlCycle::start_checks_(const CycleInputs& in, messages::BoundedText& why) const noexcept {
  if (!arms_ok_(in, &why)) return false;
  if (!observation_ok_) {
    set_text(why, "observation %s or too old", to_string(in.observation_status));
    return false;
  }
  const auto& s = config_.safety;
  for (int a = 0; a < num_arms_; ++a) {
    const Eigen::Vector3d g = grasp_point_cell(a);
    const Eigen::Vector3d p = to_eigen(in.arm[static_cast<std::size_t>(a)]->gripper_position_m);
    for (int d = 0; d < 3; ++d) {
      if (g[d] < s.workspace_min_m[d] || g[d] > s.workspace_max_m[d]) {
        set_text(why, "grasp point of arm %d outside the workspace box (axis %d: %.4f m)", a, d, g[d]);
        return false;
      }
      if (p[d] < s.workspace_min_m[d] || p[d] > s.workspace_max_m[d]) {
        set_text(why, "gripper of arm %d outside the workspace box (axis %d: %.4f m)", a, d, p[d]);
        return false;
      }
    }
  }
  return true;
}

void ControlCycle::enter_approach_(const CycleInputs& in) noexcept {
  reset_model_(in.now_ns);
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    setpoint_[k] = to_eigen(in.arm[k]->gripper_position_m);
    orientation_[k] = in.arm[k]->gripper_orientation;
    approach_target_[k] = grasp_point_cell(a);
  }
  approach_phase_ = ApproachPhase::kMoving;
  closing_since_ns_ = 0;
}

}  // namespace softgrasp::loop
