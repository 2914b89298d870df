#include "cell_runtime.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "planning_worker.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/sample_text.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/loop/bounded_text.hpp"

namespace softgrasp::daemon {
namespace {

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

void check_arms(const config::CellConfig& config) {
  const config::ChannelNames& names = config.channels;
  if (names.arm_state.empty() || names.arm_state.size() != names.gripper_command.size() ||
      names.arm_state.size() > messages::kMaxArms) {
    throw core::InputError(fmt::format(
        "{}: channels: expected 1..{} arms with one arm_state and one "
        "gripper_command channel each, got {} and {}",
        config.source_file, messages::kMaxArms, names.arm_state.size(), names.gripper_command.size()));
  }
}

dds::ParticipantSettings participant_settings(const config::CellConfig& config) {
  dds::ParticipantSettings ps;
  ps.config_file = config.dds.config_file;
  ps.domain_id = config.dds.domain_id;
  return ps;
}

/// The cycles' settings: the refactorisation runs off the loop thread (one
/// ComplianceUpdater per cycle, at realtime.factorization_priority); the
/// loop takes the newest snapshot each tick (docs/loop.md, "Compliance snapshots").
loop::CycleConfig runtime_cycle_config(const config::CellConfig& config) {
  loop::CycleConfig cycle_config = loop::cycle_config_from(config);
  cycle_config.compliance = loop::ComplianceMode::kAsynchronous;
  return cycle_config;
}

/// Why a channel the loop reads gives nothing, for Health (loop thread: no
/// allocation): the ipc layer's reason for an incompatible file (bad
/// magic, another layout, a directory...), or the failed call, or that no
/// producer has created it.
template <class T>
void channel_problem(const ipc::LatestValueReader<T>& reader,
                     char (&out)[messages::kMaxTextLength]) noexcept {
  const ipc::ConsumerAttachment& a = reader.attachment();
  const char* name = a.name().c_str();
  if (a.state() == ipc::AttachState::kIncompatible && a.incompatibility()) {
    const int n = std::snprintf(out, sizeof(out), "incompatible (%s): ", name);
    if (n > 0 && static_cast<std::size_t>(n) < sizeof(out))
      (void)ipc::describe_to(*a.incompatibility(), out + n, sizeof(out) - static_cast<std::size_t>(n));
  } else if (a.state() == ipc::AttachState::kAbsent && a.last_error() != 0 && a.last_error() != ENOENT) {
    std::snprintf(out, sizeof(out), "absent (%s): %s: %s", name, a.last_error_call(),
                  strerrordesc_np(a.last_error()));
  } else {
    std::snprintf(out, sizeof(out), "absent (%s: no producer)", name);
  }
}

// The journal tells the story of the cell: every mode transition and
// event with its reason, every reply, every change of a device's health.
// These run on the bridge's publisher thread (as it writes each sample),
// never on the loop thread.

void log_transition(const messages::ModeTransition& t) noexcept {
  try {
    const std::string_view reason = dds::text_of(t.reason);
    if (t.from == t.to) {
      spdlog::info("mode {}: {}", loop::to_string(t.to), reason);
    } else {
      spdlog::log(t.to == messages::Mode::kFault ? spdlog::level::warn : spdlog::level::info,
                  "mode {} -> {}: {}", loop::to_string(t.from), loop::to_string(t.to), reason);
    }
  } catch (...) {  // a log line is never worth the publisher thread
  }
}

void log_reply(const messages::CommandReply& r) noexcept {
  try {
    spdlog::log(r.accepted ? spdlog::level::info : spdlog::level::warn, "reply to request {}: {}: {}",
                r.request_id, r.accepted ? "accepted" : "rejected", dds::text_of(r.reason));
  } catch (...) {
  }
}

/// Logs a device's health when its state changes, or its text while in
/// error (the reason may change: absent → incompatible). The daemon's own
/// health is told by its mode transitions.
class HealthLog {
 public:
  void operator()(const messages::Health& h) noexcept {
    try {
      const std::string component(dds::text_of(h.component));
      if (component == "softgraspd") return;
      const std::string text(dds::text_of(h.text));
      auto [it, first] = last_->try_emplace(component, h.state, text);
      if (!first && it->second.first == h.state &&
          (h.state != messages::HealthState::kError || it->second.second == text))
        return;
      it->second = {h.state, text};
      const auto level = h.state == messages::HealthState::kOk      ? spdlog::level::info
                         : h.state == messages::HealthState::kError ? spdlog::level::err
                                                                    : spdlog::level::warn;
      spdlog::log(level, "health {}: {}: {}", component, dds::health_name(h.state), text);
    } catch (...) {
    }
  }

 private:
  std::shared_ptr<std::map<std::string, std::pair<messages::HealthState, std::string>>> last_ =
      std::make_shared<std::map<std::string, std::pair<messages::HealthState, std::string>>>();
};

bool swappable(messages::Mode mode) noexcept {
  // The new cycle starts idle and holding: swap only while the gripper is
  // not engaged with the task.
  return mode == messages::Mode::kIdle || mode == messages::Mode::kPlanned;
}

}  // namespace

void check_cell_setup(const config::CellConfig& config, const fem::Scene& scene) {
  check_arms(config);
  const config::ChannelNames& names = config.channels;
  (void)ipc::segment_name(config.name, names.key_points);
  (void)ipc::segment_name(config.name, names.cloud);
  for (const std::string& n : names.arm_state) (void)ipc::segment_name(config.name, n);
  for (const std::string& n : names.gripper_command) (void)ipc::segment_name(config.name, n);
  dds::check_configuration(participant_settings(config));
  const loop::ControlCycle initial(
      scene, PlanningWorker::initial_setup(scene, static_cast<int>(names.arm_state.size())),
      runtime_cycle_config(config));
}

CellRuntime::CellRuntime(const config::CellConfig& config, const fem::Scene& scene)
    : config_(config),
      scene_(scene),
      period_s_(1.0 / config.loop_rate_hz),
      stats_period_ns_(seconds_to_ns(config.dds.stats_period_s)) {
  check_arms(config);
  const config::ChannelNames& names = config.channels;
  // shm: readers tolerate absent producers (they report kAbsent until one
  // appears); the daemon is the producer of the command rings.
  ipc::ReaderOptions kp(ipc::segment_name(config.name, names.key_points));
  kp.stale_after_ns = seconds_to_ns(config.safety.observation_timeout_s);
  key_points_ = std::make_unique<ipc::LatestValueReader<ipc::KeyPointObservation>>(kp);
  loop::LoopChannels lc;
  lc.key_points = key_points_.get();
  for (std::size_t a = 0; a < names.arm_state.size(); ++a) {
    ipc::ReaderOptions ro(ipc::segment_name(config.name, names.arm_state[a]));
    ro.stale_after_ns = seconds_to_ns(config.safety.arm_state_timeout_s);
    arm_states_.push_back(std::make_unique<ipc::LatestValueReader<ipc::ArmState>>(ro));
    ipc::WriterOptions wo(ipc::segment_name(config.name, names.gripper_command[a]));
    wo.group = names.shm_group;
    gripper_commands_.push_back(std::make_unique<ipc::RingWriter<ipc::GripperCommand>>(wo));
    lc.arm_states[a] = arm_states_.back().get();
    lc.gripper_commands[a] = gripper_commands_.back().get();
  }

  // DDS: the bridge owns the DDS threads; the queues are ours (heap: ~1 MB).
  const dds::ParticipantSettings ps = participant_settings(config);
  participant_ = std::make_unique<dds::Participant>(ps);
  channels_ = std::make_unique<dds::BridgeChannels>();
  dds::BridgeSettings bs;
  bs.topic_prefix = config.dds.topic_prefix;
  bs.state_deadline_s = 10.0 * period_s_;
  bs.stats_deadline_s = 3.0 * config.dds.stats_period_s;
  bs.on_transition = log_transition;
  bs.on_health = HealthLog{};
  bs.on_reply = log_reply;
  bridge_ = std::make_unique<dds::DdsBridge>(*participant_, *channels_, bs);
  spdlog::info("DDS: domain {} ({}), topic prefix '{}'", ps.domain_id, participant_->config_source(),
               bs.topic_prefix);

  // The loop reads commands from the bridge's slot; goals and plans come
  // through the bundles (the planning thread converts them). LoopIo pushes
  // the cycle's state, transitions and replies into the bridge's queues and
  // counts what a full queue dropped (LoopIoCounters, in Health).
  lc.commands = &channels_->command;
  lc.states = &channels_->tissue_state;
  lc.transitions = &channels_->transitions;
  lc.replies = &channels_->replies;
  io_ = std::make_unique<loop::LoopIo>(lc);

  planner_ =
      std::make_unique<PlanningWorker>(config, scene, runtime_cycle_config(config), exchange_, *channels_);
  active_ = planner_->initial_bundle().release();
  exchange_.mode = static_cast<std::uint8_t>(active_->cycle->mode());
}

CellRuntime::~CellRuntime() {
  shutdown();
  planner_.reset();
  delete active_;
}

void CellRuntime::start() {
  if (started_) return;
  started_ = true;
  bridge_->start();
  planner_->start();
}

void CellRuntime::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  // The loop thread has been joined: this thread is now the only producer.
  if (has_last_output_) {
    for (std::size_t a = 0; a < gripper_commands_.size(); ++a) {
      ipc::GripperCommand hold = out_.commands[a];
      hold.sequence += 1;
      hold.mode = ipc::CommandMode::kHold;
      hold.gripper = ipc::GripperAction::kKeep;
      if (!gripper_commands_[a]->push(hold))
        spdlog::error("final hold for arm {} not delivered (ring full)", a);
    }
    if (!channels_->tissue_state.try_push(out_.state, out_.state.time_ns))
      spdlog::warn("final state dropped");
    channels_->wakeup.notify();
    spdlog::info("final state: mode {}, step {}, e_f {:.3g} m; hold commanded",
                 loop::to_string(out_.state.mode), out_.state.step, out_.state.feature_error_m);
  }
  if (planner_) planner_->stop();
  if (started_) bridge_->stop();
}

void CellRuntime::maybe_swap_() noexcept {
  if (exchange_.pending.load(std::memory_order_acquire) == nullptr) return;
  const messages::Mode mode = active_->cycle->mode();
  if (!swappable(mode)) {
    // Never left waiting for a later idle (a reset drops goals): refused
    // now, and the planning thread says so.
    if (exchange_.refused.load(std::memory_order_acquire) != nullptr)
      return;  // the last one not answered yet
    CycleBundle* refused = exchange_.pending.exchange(nullptr, std::memory_order_acq_rel);
    if (refused == nullptr) return;
    refused->refused_in = mode;
    exchange_.refused.store(refused, std::memory_order_release);
    return;
  }
  if (exchange_.retired.load(std::memory_order_acquire) != nullptr) return;  // previous one not collected yet
  CycleBundle* next = exchange_.pending.exchange(nullptr, std::memory_order_acq_rel);
  if (next == nullptr) return;
  exchange_.retired.store(active_, std::memory_order_release);
  active_ = next;
  swaps_.fetch_add(1, std::memory_order_relaxed);
  // "goal accepted" once its cycle is in use: the next `plan` reaches it.
  if (next->has_reply) (void)channels_->replies.try_push(next->reply);
}

rt::TickAction CellRuntime::on_tick(const rt::TickInfo& tick) noexcept {
  maybe_swap_();
  io_->read(tick.now_ns, tick.consecutive_overruns, in_);
  // Each command once: a cycle swapped in must not act again on the last one.
  if (in_.command_sequence == command_seen_) {
    in_.command = nullptr;
    in_.command_sequence = 0;
  } else {
    command_seen_ = in_.command_sequence;
  }
  // The bundle's goal and plan: sequence 1 is new to the (fresh) cycle once.
  in_.goal = active_->goal.get();
  in_.goal_sequence = active_->goal ? 1 : 0;
  in_.plan = active_->plan.get();
  in_.plan_sequence = active_->plan ? 1 : 0;

  loop::ControlCycle& cycle = *active_->cycle;
  cycle.step(in_, out_);
  io_->write(out_);
  has_last_output_ = true;

  if ((out_.flags & loop::flags::kPlanRequested) != 0) {
    exchange_.plan_request_id.store(out_.has_reply ? out_.reply.request_id : 0, std::memory_order_relaxed);
    exchange_.plan_request_goal.store(active_->goal ? active_->goal->request_id : 0,
                                      std::memory_order_relaxed);
    exchange_.plan_requests.fetch_add(1, std::memory_order_release);
  }
  dds::BridgeChannels& ch = *channels_;
  messages::CommandReply planner_reply;
  // The planning thread's replies (rejections: an accepted goal's reply
  // comes with its cycle, above) go out at once.
  while (exchange_.replies.try_pop(planner_reply)) (void)ch.replies.try_push(planner_reply);
  if (tick.now_ns >= next_stats_ns_ && tick.window != nullptr) {
    if (next_stats_ns_ != 0) {
      messages::LoopStatistics stats = tick.window->to_message(period_s_, tick.now_ns);
      const std::uint64_t window_overruns = tick.total_overruns - overruns_at_last_stats_;
      overruns_at_last_stats_ = tick.total_overruns;
      stats.overruns = tick.total_overruns;
      (void)ch.loop_stats.try_push(stats, tick.now_ns);
      publish_health_(tick, window_overruns);
      tick.window->reset();
    }
    next_stats_ns_ = tick.now_ns + stats_period_ns_;
  }
  ch.wakeup.notify();
  exchange_.mode.store(static_cast<std::uint8_t>(cycle.mode()), std::memory_order_release);
  return rt::TickAction::kContinue;
}

void CellRuntime::publish_health_(const rt::TickInfo& tick, std::uint64_t window_overruns) noexcept {
  using messages::HealthState;
  dds::BridgeChannels& ch = *channels_;
  messages::Health h;
  h.time_ns = tick.now_ns;
  // The daemon: its mode and the loop's timing over the last window.
  const messages::Mode mode = active_->cycle->mode();
  loop::set_text(h.component, "softgraspd");
  h.state = mode == messages::Mode::kFault ? HealthState::kError
            : window_overruns > 0          ? HealthState::kWarning
                                           : HealthState::kOk;
  h.fault_codes = static_cast<std::uint32_t>(out_.flags);
  // Samples a full queue dropped (the publisher thread fell behind): a
  // warning for the window they were dropped in, and the total in the text.
  const loop::LoopIoCounters& io = io_->counters();
  const std::uint64_t dropped = io.states_dropped + io.transitions_dropped + io.replies_dropped;
  if (dropped > drops_at_last_stats_ && h.state == HealthState::kOk) h.state = HealthState::kWarning;
  drops_at_last_stats_ = dropped;
  loop::set_text(h.text, "mode %s, %llu overrun(s) in the last %.1f s, %llu sample(s) dropped since start",
                 loop::to_string(mode), static_cast<unsigned long long>(window_overruns),
                 config_.dds.stats_period_s, static_cast<unsigned long long>(dropped));
  (void)ch.health.try_push(h, tick.now_ns);
  // The camera and the arms, as the loop sees their channels.
  const auto device_state = [](loop::InputStatus s) {
    switch (s) {
      case loop::InputStatus::kFresh:
        return HealthState::kOk;
      case loop::InputStatus::kStale:
        return HealthState::kStale;
      case loop::InputStatus::kAbsent:
        return HealthState::kError;
    }
    return HealthState::kError;
  };
  h = messages::Health{};
  h.time_ns = tick.now_ns;
  loop::set_text(h.component, "camera");
  h.state = device_state(in_.observation_status);
  char problem[messages::kMaxTextLength];
  if (in_.observation_status == loop::InputStatus::kAbsent) {
    channel_problem(*key_points_, problem);
    loop::set_text(h.text, "key points %s", problem);
  } else if (in_.observation != nullptr) {
    loop::set_text(h.text, "key points %s, frame %llu, age %.1f ms", loop::to_string(in_.observation_status),
                   static_cast<unsigned long long>(in_.observation->frame_id),
                   1e-6 * static_cast<double>(tick.now_ns - in_.observation->capture_time_ns));
  } else {
    loop::set_text(h.text, "key points %s", loop::to_string(in_.observation_status));
  }
  (void)ch.health.try_push(h, tick.now_ns);
  for (std::size_t a = 0; a < arm_states_.size() && a < loop::kMaxArms; ++a) {
    h = messages::Health{};
    h.time_ns = tick.now_ns;
    loop::set_text(h.component, "arm%zu", a);
    h.state = device_state(in_.arm_status[a]);
    const ipc::ArmState* arm = in_.arm[a];
    if (in_.arm_status[a] == loop::InputStatus::kAbsent) {
      channel_problem(*arm_states_[a], problem);
      loop::set_text(h.text, "state %s", problem);
    } else if (arm != nullptr) {
      h.fault_codes = arm->fault_bits;
      if (arm->fault_bits != 0 && h.state == HealthState::kOk) h.state = HealthState::kError;
      loop::set_text(h.text, "state %s, fault bits 0x%x, driver state %u", loop::to_string(in_.arm_status[a]),
                     arm->fault_bits, static_cast<unsigned>(arm->driver_state));
    } else {
      loop::set_text(h.text, "state %s", loop::to_string(in_.arm_status[a]));
    }
    (void)ch.health.try_push(h, tick.now_ns);
  }
}

std::string CellRuntime::status_text(const rt::LoopProgress& progress) const {
  return fmt::format("running at {} Hz, mode {}: {} ticks, {} overruns, {} cycle swaps", config_.loop_rate_hz,
                     loop::to_string(mode()), progress.ticks, progress.overruns, swaps_.load());
}

}  // namespace softgrasp::daemon
