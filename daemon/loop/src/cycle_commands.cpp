// ControlCycle: operator commands (a reply for each), goals and plans, each
// acted on once (when its slot's sequence changes), and what `start` sets up.

#include <limits>

#include "cycle_impl.hpp"
#include "softgrasp/loop/bounded_text.hpp"

namespace softgrasp::loop {

using messages::CommandKind;

void ControlCycle::Impl::handle_goal(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.goal == nullptr || in.goal_sequence == 0 || in.goal_sequence == task_.last_goal_seq) return;
  task_.last_goal_seq = in.goal_sequence;
  const messages::Goal& g = *in.goal;
  const auto id = static_cast<unsigned long long>(g.request_id);
  const auto n_f = static_cast<std::size_t>(features_.size());
  if (g.key_point_count != n_f) {
    modes_.note(
        in.now_ns, out,
        "goal %llu rejected: %u key points, the loop's model has %zu features (scene order; convert other "
        "goals "
        "with the planner)",
        id, g.key_point_count, n_f);
    return;
  }
  if (g.arm_count != static_cast<std::uint32_t>(num_arms_)) {
    modes_.note(in.now_ns, out, "goal %llu rejected: %u arms, the loop's model has %d", id, g.arm_count,
                num_arms_);
    return;
  }
  if (modes_.mode() == Mode::kFault) {
    modes_.note(in.now_ns, out, "goal %llu rejected: in fault (reset first)", id);
    return;
  }
  features_.set_target(g);
  task_.goal_set = true;
  task_.goal_request_id = g.request_id;
  progress_.restart(std::numeric_limits<double>::infinity());
  // A goal that comes with its plan (softgraspd's planned cycle) was told
  // when it came alone; "goal N and plan M ready" follows, so the journal
  // does not say "accepted" twice for one goal.
  const bool with_its_plan =
      in.plan != nullptr && in.plan_sequence != 0 && in.plan_sequence != task_.last_plan_seq;
  if (!with_its_plan) modes_.note(in.now_ns, out, "goal %llu accepted (%zu features)", id, n_f);
}

void ControlCycle::Impl::handle_plan(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.plan == nullptr || in.plan_sequence == 0 || in.plan_sequence == task_.last_plan_seq) return;
  task_.last_plan_seq = in.plan_sequence;
  const messages::GraspPlan& p = *in.plan;
  const auto id = static_cast<unsigned long long>(p.request_id);
  bool same = p.arm_count == static_cast<std::uint32_t>(num_arms_);
  for (int a = 0; same && a < num_arms_; ++a) {
    same = p.chosen_nodes[static_cast<std::size_t>(a)] == topology_.grasp_ids[static_cast<std::size_t>(a)];
  }
  if (!same) {
    modes_.note(
        in.now_ns, out,
        "plan %llu rejected: its grasp nodes differ from the loop's model (node %u): needs a new cycle", id,
        topology_.grasp_ids[0]);
    return;
  }
  if (modes_.mode() != Mode::kIdle && modes_.mode() != Mode::kPlanned) {
    modes_.note(in.now_ns, out, "plan %llu ignored in mode %s", id, to_string(modes_.mode()));
    return;
  }
  task_.plan_accepted = true;
  task_.plan_request_id = p.request_id;
}

void ControlCycle::Impl::handle_command(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (in.command == nullptr || in.command_sequence == 0 || in.command_sequence == task_.last_command_seq)
    return;
  task_.last_command_seq = in.command_sequence;
  const messages::Command& c = *in.command;
  const auto id = static_cast<unsigned long long>(c.request_id);
  out.has_reply = true;
  out.reply.request_id = c.request_id;
  messages::BoundedText& reason = out.reply.reason;
  const Mode before = modes_.mode();
  const auto refuse = [&] {
    out.reply.accepted = false;
    set_text(reason, "%s: not allowed in mode %s", to_string(c.kind), to_string(before));
  };
  switch (c.kind) {
    case CommandKind::kPlan:
      if (before != Mode::kIdle && before != Mode::kPlanned) return refuse();
      if (!task_.goal_set) {
        out.reply.accepted = false;
        set_text(reason, "plan: no goal (send a goal first)");
        return;
      }
      out.flags |= flags::kPlanRequested;
      out.reply.accepted = true;
      set_text(reason, "planning requested for goal %llu",
               static_cast<unsigned long long>(task_.goal_request_id));
      return;
    case CommandKind::kStart: {
      if (before != Mode::kPlanned) return refuse();
      messages::BoundedText why;
      update_grasp_points();
      if (!gate_.start_allowed(in, grasp_points_, why)) {
        out.reply.accepted = false;
        set_text(reason, "start refused: %s", why.chars.data());
        return;
      }
      (void)modes_.raise(Event::kStart, in.now_ns, out, "operator start (request %llu)", id);
      start_approach(in);
      break;
    }
    case CommandKind::kPause:
      if (!modes_.raise(Event::kPause, in.now_ns, out, "operator pause (request %llu)", id)) return refuse();
      break;
    case CommandKind::kResume:
      if (!modes_.raise(Event::kResume, in.now_ns, out, "operator resume (request %llu)", id))
        return refuse();
      break;
    case CommandKind::kStop:
      if (!modes_.raise(Event::kStop, in.now_ns, out, "operator stop (request %llu): holding, task dropped",
                        id)) {
        return refuse();
      }
      task_.goal_set = task_.plan_accepted = false;
      break;
    case CommandKind::kReset:
      if (!modes_.raise(Event::kReset, in.now_ns, out, "operator reset (request %llu)", id)) return refuse();
      task_.goal_set = task_.plan_accepted = false;
      reset_model(in.now_ns);
      break;
    case CommandKind::kAbort:
      if (!modes_.raise(Event::kAbort, in.now_ns, out, "operator abort (request %llu): quick stop", id)) {
        return refuse();
      }
      commander_.quick_stop();
      break;
  }
  out.reply.accepted = true;
  set_text(reason, "%s: %s -> %s", to_string(c.kind), to_string(before), to_string(modes_.mode()));
}

void ControlCycle::Impl::start_approach(const CycleInputs& in) noexcept {
  reset_model(in.now_ns);  // the tissue is assumed at rest when the approach starts
  update_grasp_points();
  approach_.begin(in, grasp_points_, grasp_.position);
  commander_.keep_orientation(in);
}

}  // namespace softgrasp::loop
