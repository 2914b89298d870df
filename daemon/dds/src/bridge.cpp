#include "softgrasp/dds/bridge.hpp"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>

#include <cstdarg>
#include <cstdio>

#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/conversions.hpp"

namespace softgrasp::dds {

namespace {

/// Why a goal as it came off the wire cannot be planned, into `why` ("" if
/// it can): its key-point lists must pair up (current i with target i).
/// Longer sequences than the IDL bounds never arrive (Cyclone drops them).
void goal_problem(const softgrasp_msg_Goal& g, char (&why)[messages::kMaxTextLength]) noexcept {
  why[0] = '\0';
  if (g.key_point_current_m._length != g.key_point_target_m._length) {
    std::snprintf(why, sizeof(why),
                  "goal rejected: %u current and %u target key points (expected a target for each current "
                  "key point)",
                  g.key_point_current_m._length, g.key_point_target_m._length);
  } else if (g.key_point_current_m._length > messages::kMaxFeatures) {
    std::snprintf(why, sizeof(why), "goal rejected: %u key points, a goal carries at most %u",
                  g.key_point_current_m._length, messages::kMaxFeatures);
  } else if (g.cloud._length > messages::kMaxGoalPoints) {
    std::snprintf(why, sizeof(why), "goal rejected: %u cloud points, a goal carries at most %u",
                  g.cloud._length, messages::kMaxGoalPoints);
  }
}

// A deadline near 0 (3 x a stats period of 1e-300 s) kept Cyclone's
// timed-event thread spinning, and dds_delete, hence the daemon's stop,
// never returned. 1 ms is 10 periods of the fastest loop (10 kHz); a day
// is far past any stats period.
constexpr double kMinDeadline_s = 1e-3;
constexpr double kMaxDeadline_s = 86400.0;

TopicQos with_deadline(TopicId id, double deadline_s, const char* field) {
  if (deadline_s != 0.0 && !(deadline_s >= kMinDeadline_s && deadline_s <= kMaxDeadline_s)) {
    throw core::InputError(
        fmt::format("DDS bridge: {}: expected 0 (the topic's own) or a deadline in [{:g}, {:g}] s, got {:g}",
                    field, kMinDeadline_s, kMaxDeadline_s, deadline_s));
  }
  TopicQos q = topic_qos(id);
  if (deadline_s > 0.0) q.deadline_s = deadline_s;
  return q;
}
}  // namespace

struct DdsBridge::Scratch {
  messages::TissueState state;
  messages::ModeTransition transition;
  messages::GraspPlan plan;
  messages::LoopStatistics stats;
  messages::Health health;
  messages::CommandReply reply;
  messages::Goal goal;
  messages::Command command;
};

DdsBridge::DdsBridge(const Participant& participant, BridgeChannels& channels, const BridgeSettings& settings)
    : channels_(channels),
      settings_(settings),
      state_writer_(participant, settings.topic_prefix,
                    with_deadline(TopicId::kTissueState, settings.state_deadline_s, "state_deadline_s")),
      transition_writer_(participant, settings.topic_prefix),
      plan_writer_(participant, settings.topic_prefix),
      stats_writer_(participant, settings.topic_prefix,
                    with_deadline(TopicId::kLoopStatistics, settings.stats_deadline_s, "stats_deadline_s")),
      health_writer_(participant, settings.topic_prefix),
      reply_writer_(participant, settings.topic_prefix),
      reject_writer_(participant, settings.topic_prefix),
      goal_reader_(participant, settings.topic_prefix),
      command_reader_(participant, settings.topic_prefix),
      waitset_(check(dds_create_waitset(participant.handle()), "dds_create_waitset", "the command thread")),
      stop_guard_(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition",
                        "the command thread")),
      scratch_(std::make_unique<Scratch>()) {
  // The waitset is the bridge's own (the readers' waitsets serve
  // wait()/take_within() callers); conditions can sit in several.
  check(dds_waitset_attach(waitset_.get(), goal_reader_.read_condition(), 1), "dds_waitset_attach",
        goal_reader_.name());
  check(dds_waitset_attach(waitset_.get(), command_reader_.read_condition(), 2), "dds_waitset_attach",
        command_reader_.name());
  check(dds_waitset_attach(waitset_.get(), stop_guard_.get(), 0), "dds_waitset_attach", "the stop guard");
}

DdsBridge::~DdsBridge() {
  stop();
  (void)dds_waitset_detach(waitset_.get(), goal_reader_.read_condition());
  (void)dds_waitset_detach(waitset_.get(), command_reader_.read_condition());
  (void)dds_waitset_detach(waitset_.get(), stop_guard_.get());
}

void DdsBridge::start() {
  if (running_.exchange(true)) return;
  stopping_.store(false);
  publisher_ = std::thread([this] { publisher_main(); });
  commands_ = std::thread([this] { command_main(); });
}

void DdsBridge::stop() {
  if (!running_.load()) return;
  stopping_.store(true);
  channels_.wakeup.notify();
  (void)dds_set_guardcondition(stop_guard_.get(), true);
  if (publisher_.joinable()) publisher_.join();
  if (commands_.joinable()) commands_.join();
  (void)dds_set_guardcondition(stop_guard_.get(), false);
  running_.store(false);
}

std::uint64_t DdsBridge::queue_drops() const noexcept {
  return channels_.tissue_state.dropped() + channels_.transitions.dropped() + channels_.plans.dropped() +
         channels_.loop_stats.dropped() + channels_.health.dropped() + channels_.replies.dropped();
}

void DdsBridge::count(dds_return_t rc) noexcept {
  if (rc == DDS_RETCODE_OK) {
    counters_.written.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
  }
}

bool DdsBridge::drain_once() {
  bool any = false;
  Scratch& s = *scratch_;
  // Transitions before state, so a reader sees the mode change's reason no
  // later than the first state in the new mode.
  while (channels_.transitions.try_pop(s.transition)) {
    count(transition_writer_.write(s.transition));
    if (settings_.on_transition) settings_.on_transition(s.transition);
    any = true;
  }
  while (channels_.tissue_state.try_pop(s.state)) {
    count(state_writer_.write(s.state));
    any = true;
  }
  while (channels_.plans.try_pop(s.plan)) {
    count(plan_writer_.write(s.plan));
    any = true;
  }
  while (channels_.loop_stats.try_pop(s.stats)) {
    count(stats_writer_.write(s.stats));
    any = true;
  }
  while (channels_.health.try_pop(s.health)) {
    count(health_writer_.write(s.health));
    if (settings_.on_health) settings_.on_health(s.health);
    any = true;
  }
  while (channels_.replies.try_pop(s.reply)) {
    count(reply_writer_.write(s.reply));
    if (settings_.on_reply) settings_.on_reply(s.reply);
    any = true;
  }
  return any;
}

void DdsBridge::publisher_main() {
  if (settings_.publisher_priority > 0) {
    sched_param param{};
    param.sched_priority = settings_.publisher_priority;
    publisher_realtime_.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0);
  }
  const auto idle = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(settings_.idle_poll_s > 0.0 ? settings_.idle_poll_s : 0.005));
  while (!stopping_.load(std::memory_order_acquire)) {
    const std::uint32_t seen = channels_.wakeup.sequence();
    if (!drain_once()) channels_.wakeup.wait_for(seen, idle);
  }
  // What the daemon queued before stop() (the final state, the last
  // replies) still goes out.
  (void)drain_once();
}

void DdsBridge::reject(std::uint64_t request_id, const char* format, ...) noexcept {
  counters_.rejected.fetch_add(1, std::memory_order_relaxed);
  messages::CommandReply reply;
  reply.request_id = request_id;
  reply.accepted = false;
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(reply.reason.chars.data(), reply.reason.chars.size(), format, args);
  va_end(args);
  count(reject_writer_.write(reply));
  if (settings_.on_reply) settings_.on_reply(reply);
}

void DdsBridge::command_main() {
  Scratch& s = *scratch_;
  char why[messages::kMaxTextLength];
  while (!stopping_.load(std::memory_order_acquire)) {
    (void)dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(100));
    for (;;) {
      std::uint64_t id = 0;
      const TakeResult r = goal_reader_.take_c([&](const softgrasp_msg_Goal& wire) {
        id = wire.request_id;
        goal_problem(wire, why);
        if (why[0] == '\0') (void)from_wire(wire, s.goal);
      });
      if (r == TakeResult::kNone || r == TakeResult::kError) break;
      if (r != TakeResult::kSample) continue;
      if (why[0] != '\0') {
        reject(id, "%s", why);
        continue;
      }
      // Every goal is answered: by the planning thread once it is in force
      // or refused, or here when too many are waiting.
      if (!channels_.goals.try_push(s.goal)) {
        reject(id,
               "goal rejected: %u goals are waiting to be planned (the daemon is busy); send it again later",
               messages::kGoalQueueCapacity);
        continue;
      }
      counters_.goals.fetch_add(1, std::memory_order_relaxed);
    }
    for (;;) {
      std::uint32_t kind = 0;
      const TakeResult r = command_reader_.take_c([&](const softgrasp_msg_Command& wire) {
        kind = wire.kind;
        s.command.request_id = wire.request_id;
        if (kind < messages::kCommandKindNames.size()) (void)from_wire(wire, s.command);
      });
      if (r == TakeResult::kNone || r == TakeResult::kError) break;
      if (r != TakeResult::kSample) continue;
      if (kind >= messages::kCommandKindNames.size()) {
        // Never handed to the loop: an unknown kind has no safe meaning.
        reject(s.command.request_id,
               "command rejected: unknown command kind %u (expected 0-6: plan, start, pause, resume, stop, "
               "abort, reset)",
               kind);
        continue;
      }
      channels_.command.write(s.command);
      counters_.commands.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

}  // namespace softgrasp::dds
