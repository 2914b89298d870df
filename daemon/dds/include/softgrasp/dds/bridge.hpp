#pragma once
// DdsBridge: the daemon's DDS side, on two non-RT threads.
//
//   loop / planner / daemon ──push──► BridgeChannels queues ──► publisher thread ──dds_write──► DDS
//   DDS ──► command thread (waitset) ──write──► BridgeChannels command slot ──read──► loop
//   DDS ──► command thread ──push──► BridgeChannels goal queue ──pop──► planning thread
//
// The RT loop never calls DDS: it pushes into InProcessQueue (lock-free,
// drop-newest when full, counted) and calls channels.wakeup.notify(); it
// reads commands from InProcessSlot (latest value wins: a command
// superseded before the loop's next tick is not seen; the loop answers each
// command it does see with a CommandReply pushed into `replies`). Goals
// queue for the planning thread, so each one is answered; the command
// thread itself answers what it refuses (a command kind it does not know, a
// goal with unequal key-point lists, a goal that finds the queue full).
// Each queue has ONE producer thread (SPSC): tissue_state, transitions and
// loop_stats the loop; plans the planner thread; health and replies the
// daemon's supervisor (or the loop) — never two of them on one queue.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "softgrasp/dds/endpoint.hpp"
#include "softgrasp/dds/wakeup.hpp"
#include "softgrasp/messages/in_process_queue.hpp"
#include "softgrasp/messages/sample_queues.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::dds {

/// The hand-over between the daemon's threads and the bridge. Owned by the
/// daemon (allocated in setup), referenced by the loop and the bridge.
struct BridgeChannels {
  messages::TissueStateQueue tissue_state;
  messages::TransitionQueue transitions;
  messages::PlanQueue plans;
  messages::LoopStatisticsQueue loop_stats;
  messages::HealthQueue health;
  messages::ReplyQueue replies;
  /// Goals in arrival order (command thread → the planning thread).
  messages::GoalQueue goals;
  messages::InProcessSlot<messages::Command> command;
  /// Producers call notify() after pushing (RT-safe).
  Wakeup wakeup;
};

struct BridgeSettings {
  std::string topic_prefix = "softgrasp";
  /// Deadline of tissue_state (0: the table's); e.g. 10 loop periods [s].
  double state_deadline_s = 0.0;
  /// Deadline of loop_stats (0: the table's); e.g. 3 × stats_period_s [s].
  double stats_deadline_s = 0.0;
  /// Publisher idle poll: the longest a sample waits if a producer forgot notify() [s].
  double idle_poll_s = 0.005;
  /// SCHED_FIFO priority of the publisher thread (below the loop's); 0:
  /// SCHED_OTHER. Best effort: if the process may not (no CAP_SYS_NICE /
  /// RLIMIT_RTPRIO), it runs at SCHED_OTHER and publisher_realtime() says so.
  int publisher_priority = 0;
  /// Called after a sample is written (the daemon logs them: the RT loop
  /// never does). on_transition and on_health run on the publisher thread;
  /// on_reply on the publisher thread, and on the command thread for the
  /// replies it writes itself. Must not throw; optional.
  std::function<void(const messages::ModeTransition&)> on_transition;
  std::function<void(const messages::Health&)> on_health;
  std::function<void(const messages::CommandReply&)> on_reply;
};

/// Counters (any thread may read; relaxed).
struct BridgeCounters {
  std::atomic<std::uint64_t> written{0};       ///< samples written, all topics
  std::atomic<std::uint64_t> write_errors{0};  ///< dds_write failures
  std::atomic<std::uint64_t> goals{0};         ///< goals queued for the planning thread
  std::atomic<std::uint64_t> commands{0};      ///< commands handed to the slot
  /// Inbound samples the command thread answered itself with a rejection.
  std::atomic<std::uint64_t> rejected{0};
};

class DdsBridge {
 public:
  /// Creates every writer and reader (throws DdsError naming the topic).
  DdsBridge(const Participant& participant, BridgeChannels& channels, const BridgeSettings& settings = {});
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;
  ~DdsBridge();

  /// Starts the two threads (once).
  void start();
  /// Drains what is queued, stops and joins both threads. Idempotent; bounded
  /// (the command thread wakes at most every 100 ms, the publisher at once).
  void stop();
  [[nodiscard]] bool running() const noexcept { return running_.load(); }

  [[nodiscard]] const BridgeCounters& counters() const noexcept { return counters_; }
  /// True once the publisher thread got the SCHED_FIFO priority it was asked for.
  [[nodiscard]] bool publisher_realtime() const noexcept { return publisher_realtime_.load(); }
  /// Drops of the loop-side queues (full queue), summed over all six.
  [[nodiscard]] std::uint64_t queue_drops() const noexcept;

 private:
  void publisher_main();
  void command_main();
  /// One pass over every queue; true if anything was written.
  bool drain_once();
  void count(dds_return_t rc) noexcept;
  /// A rejected reply from the command thread.
  [[gnu::format(printf, 3, 4)]] void reject(std::uint64_t request_id, const char* format, ...) noexcept;

  BridgeChannels& channels_;
  BridgeSettings settings_;
  Writer<TissueStateTopic> state_writer_;
  Writer<ModeTransitionTopic> transition_writer_;
  Writer<GraspPlanTopic> plan_writer_;
  Writer<LoopStatisticsTopic> stats_writer_;
  Writer<HealthTopic> health_writer_;
  Writer<CommandReplyTopic> reply_writer_;   // publisher thread
  Writer<CommandReplyTopic> reject_writer_;  // command thread (its own wire buffer)
  Reader<GoalTopic> goal_reader_;
  Reader<CommandTopic> command_reader_;
  Entity waitset_;
  Entity stop_guard_;
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;  // big samples popped/taken into, allocated once
  BridgeCounters counters_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> publisher_realtime_{false};
  std::thread publisher_;
  std::thread commands_;
};

}  // namespace softgrasp::dds
