// DdsBridge: the publisher thread drains the loop's queues in order; the
// command thread hands goals and commands to the loop's slots; stop() joins.

#include "softgrasp/dds/bridge.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/dds/conversions.hpp"
#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using namespace std::chrono_literals;
using test::set_text;
using test::text;

class Bridge : public ::testing::Test {
 protected:
  Participant participant_{{test::loopback_config(), 0}};
  std::string prefix_ = test::unique_prefix();
  std::unique_ptr<BridgeChannels> channels_ = std::make_unique<BridgeChannels>();
  BridgeSettings settings() const {
    BridgeSettings s;
    s.topic_prefix = prefix_;
    return s;
  }
};

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 5000ms) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST_F(Bridge, PublisherDrainsTheStateQueueInOrder) {
  // A deeper reader history than the topic's keep-last-1, so the test sees
  // every sample the bridge wrote, not only the newest.
  TopicQos deep = topic_qos(TopicId::kTissueState);
  deep.history_depth = 64;
  Reader<TissueStateTopic> reader(participant_, prefix_, deep);
  DdsBridge bridge(participant_, *channels_, settings());
  ASSERT_TRUE(reader.wait_for_writers(1, 10s));
  bridge.start();

  auto s = std::make_unique<messages::TissueState>();
  constexpr std::uint64_t kCount = 12;  // < queue capacity: nothing dropped
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    s->step = i;
    ASSERT_TRUE(channels_->tissue_state.try_push(*s));
  }
  channels_->wakeup.notify();

  std::vector<std::uint64_t> steps;
  auto out = std::make_unique<messages::TissueState>();
  while (steps.size() < kCount && reader.take_within(*out, 5s) == TakeResult::kSample)
    steps.push_back(out->step);
  ASSERT_EQ(steps.size(), kCount);
  for (std::size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(steps[i], i + 1);
  bridge.stop();
  // Popped only after the stop: the queue has one consumer, the bridge.
  EXPECT_TRUE(channels_->tissue_state.try_pop(*out) == false);  // drained
  EXPECT_GE(bridge.counters().written.load(), kCount);
  EXPECT_EQ(bridge.counters().write_errors.load(), 0u);
}

TEST_F(Bridge, TransitionsPlansStatsHealthAndRepliesGoOut) {
  Reader<ModeTransitionTopic> transitions(participant_, prefix_);
  Reader<GraspPlanTopic> plans(participant_, prefix_);
  Reader<LoopStatisticsTopic> stats(participant_, prefix_);
  Reader<HealthTopic> health(participant_, prefix_);
  Reader<CommandReplyTopic> replies(participant_, prefix_);
  DdsBridge bridge(participant_, *channels_, settings());
  bridge.start();
  ASSERT_TRUE(stats.wait_for_writers(1, 10s));

  for (int i = 0; i < 3; ++i) {
    messages::ModeTransition t;
    t.from = static_cast<messages::Mode>(i);
    t.to = static_cast<messages::Mode>(i + 1);
    ASSERT_TRUE(channels_->transitions.try_push(t));
  }
  auto plan = std::make_unique<messages::GraspPlan>();
  plan->request_id = 5;
  ASSERT_TRUE(channels_->plans.try_push(*plan));
  messages::LoopStatistics ls;
  ls.steps = 500;
  ASSERT_TRUE(channels_->loop_stats.try_push(ls));
  messages::Health h;
  set_text(h.component, "softgraspd");
  ASSERT_TRUE(channels_->health.try_push(h));
  messages::CommandReply r;
  r.request_id = 12;
  r.accepted = true;
  ASSERT_TRUE(channels_->replies.try_push(r));
  channels_->wakeup.notify();

  messages::ModeTransition t;
  for (int i = 0; i < 3; ++i) {  // reliable, keep-last-16: all three, in order
    ASSERT_EQ(transitions.take_within(t, 5s), TakeResult::kSample);
    EXPECT_EQ(t.to, static_cast<messages::Mode>(i + 1));
  }
  auto got_plan = std::make_unique<messages::GraspPlan>();
  ASSERT_EQ(plans.take_within(*got_plan, 5s), TakeResult::kSample);
  EXPECT_EQ(got_plan->request_id, 5u);
  messages::LoopStatistics got_ls;
  ASSERT_EQ(stats.take_within(got_ls, 5s), TakeResult::kSample);
  EXPECT_EQ(got_ls.steps, 500u);
  messages::Health got_h;
  ASSERT_EQ(health.take_within(got_h, 5s), TakeResult::kSample);
  EXPECT_EQ(text(got_h.component), "softgraspd");
  messages::CommandReply got_r;
  ASSERT_EQ(replies.take_within(got_r, 5s), TakeResult::kSample);
  EXPECT_EQ(got_r.request_id, 12u);
  bridge.stop();
}

TEST_F(Bridge, CommandsReachTheSlotAndGoalsTheQueue) {
  DdsBridge bridge(participant_, *channels_, settings());
  bridge.start();
  Writer<CommandTopic> commands(participant_, prefix_);
  Writer<GoalTopic> goals(participant_, prefix_);
  ASSERT_TRUE(commands.wait_for_readers(1, 10s));
  ASSERT_TRUE(goals.wait_for_readers(1, 10s));

  EXPECT_EQ(channels_->command.sequence(), 0u);
  messages::Command c;
  c.request_id = 77;
  c.kind = messages::CommandKind::kStart;
  ASSERT_EQ(commands.write(c), DDS_RETCODE_OK);
  ASSERT_TRUE(eventually([&] { return channels_->command.sequence() != 0; }));
  messages::Command seen;
  ASSERT_TRUE(channels_->command.read(seen));
  EXPECT_EQ(seen.request_id, 77u);
  EXPECT_EQ(seen.kind, messages::CommandKind::kStart);

  auto g = std::make_unique<messages::Goal>();
  g->request_id = 78;
  g->arm_count = 2;
  g->key_point_count = 4;
  g->key_point_target_m[3] = {0.0, 0.0, 0.02};
  ASSERT_EQ(goals.write(*g), DDS_RETCODE_OK);
  auto got = std::make_unique<messages::Goal>();
  ASSERT_TRUE(eventually([&] { return channels_->goals.try_pop(*got); }));
  EXPECT_EQ(got->request_id, 78u);
  EXPECT_EQ(got->key_point_count, 4u);
  EXPECT_DOUBLE_EQ(got->key_point_target_m[3].z, 0.02);
  bridge.stop();
  EXPECT_EQ(bridge.counters().commands.load(), 1u);
  EXPECT_EQ(bridge.counters().goals.load(), 1u);
}

// Two goals written back to back both reach the planning thread (a slot
// would have kept only the second, and the first was never answered).
TEST_F(Bridge, GoalsBackToBackAreBothQueued) {
  DdsBridge bridge(participant_, *channels_, settings());
  bridge.start();
  Writer<GoalTopic> goals(participant_, prefix_);
  ASSERT_TRUE(goals.wait_for_readers(1, 10s));
  auto g = std::make_unique<messages::Goal>();
  g->key_point_count = 1;
  g->request_id = 1;
  ASSERT_EQ(goals.write(*g), DDS_RETCODE_OK);
  g->request_id = 2;
  ASSERT_EQ(goals.write(*g), DDS_RETCODE_OK);
  auto got = std::make_unique<messages::Goal>();
  std::vector<std::uint64_t> ids;
  ASSERT_TRUE(eventually([&] {
    while (channels_->goals.try_pop(*got)) ids.push_back(got->request_id);
    return ids.size() == 2;
  }));
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{1, 2}));
  bridge.stop();
}

// What the command thread refuses it answers itself, with the reason: a
// goal whose key-point lists do not pair up (8 current, 5 target), and a
// command kind it does not know (Cyclone would have dropped an enum value
// out of range; the IDL's kind is an integer for that reason).
TEST_F(Bridge, MismatchedGoalsAndUnknownCommandKindsAreRejectedWithAReply) {
  std::vector<std::string> logged;
  std::mutex logged_mutex;
  BridgeSettings s = settings();
  s.on_reply = [&](const messages::CommandReply& r) {
    const std::lock_guard lock(logged_mutex);
    logged.emplace_back(text(r.reason));
  };
  DdsBridge bridge(participant_, *channels_, s);
  bridge.start();
  Writer<GoalTopic> goals(participant_, prefix_);
  Writer<CommandTopic> commands(participant_, prefix_);
  Reader<CommandReplyTopic> replies(participant_, prefix_);
  ASSERT_TRUE(goals.wait_for_readers(1, 10s));
  ASSERT_TRUE(commands.wait_for_readers(1, 10s));
  ASSERT_TRUE(replies.wait_for_writers(2, 10s));

  auto wire = std::make_unique<GoalWire>();
  wire->sample.request_id = 31;
  wire->sample.arm_count = 1;
  wire->sample.key_point_current_m._length = 8;
  wire->sample.key_point_target_m._length = 5;
  ASSERT_EQ(goals.write_c(wire->sample), DDS_RETCODE_OK);
  messages::CommandReply r;
  ASSERT_EQ(replies.take_within(r, 5s), TakeResult::kSample);
  EXPECT_EQ(r.request_id, 31u);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(
      text(r.reason),
      "goal rejected: 8 current and 5 target key points (expected a target for each current key point)");
  auto none = std::make_unique<messages::Goal>();
  EXPECT_FALSE(channels_->goals.try_pop(*none)) << "a mismatched goal must not reach the planner";

  softgrasp_msg_Command c{};
  c.request_id = 32;
  c.kind = 99;
  ASSERT_EQ(commands.write_c(c), DDS_RETCODE_OK);
  ASSERT_EQ(replies.take_within(r, 5s), TakeResult::kSample);
  EXPECT_EQ(r.request_id, 32u);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(text(r.reason).find("unknown command kind 99"), std::string::npos) << text(r.reason);
  EXPECT_EQ(channels_->command.sequence(), 0u) << "an unknown kind must never reach the loop";
  bridge.stop();
  EXPECT_EQ(bridge.counters().rejected.load(), 2u);
  const std::lock_guard lock(logged_mutex);
  EXPECT_EQ(logged.size(), 2u);
}

// The hooks the daemon logs with see every transition and health sample.
TEST_F(Bridge, HooksSeeEveryTransitionHealthAndReply) {
  std::atomic<int> transitions{0}, healths{0}, replies{0};
  BridgeSettings s = settings();
  s.on_transition = [&](const messages::ModeTransition&) { ++transitions; };
  s.on_health = [&](const messages::Health&) { ++healths; };
  s.on_reply = [&](const messages::CommandReply&) { ++replies; };
  DdsBridge bridge(participant_, *channels_, s);
  bridge.start();
  messages::ModeTransition t;
  ASSERT_TRUE(channels_->transitions.try_push(t));
  ASSERT_TRUE(channels_->transitions.try_push(t));
  messages::Health h;
  ASSERT_TRUE(channels_->health.try_push(h));
  messages::CommandReply r;
  ASSERT_TRUE(channels_->replies.try_push(r));
  channels_->wakeup.notify();
  EXPECT_TRUE(eventually([&] { return transitions == 2 && healths == 1 && replies == 1; }));
  bridge.stop();
}

TEST_F(Bridge, StopIsBoundedIdempotentAndFlushesTheQueue) {
  Reader<CommandReplyTopic> replies(participant_, prefix_);
  auto bridge = std::make_unique<DdsBridge>(participant_, *channels_, settings());
  bridge->start();
  ASSERT_TRUE(replies.wait_for_writers(1, 10s));
  messages::CommandReply r;
  r.request_id = 99;
  ASSERT_TRUE(channels_->replies.try_push(r));  // no notify: stop() must still send it
  const auto t0 = std::chrono::steady_clock::now();
  bridge->stop();
  bridge->stop();
  EXPECT_FALSE(bridge->running());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);  // a hang bound, not a timing assert
  messages::CommandReply got;
  ASSERT_EQ(replies.take_within(got, 5s), TakeResult::kSample);
  EXPECT_EQ(got.request_id, 99u);
  bridge.reset();  // destructor after stop: no double join
}

// A deadline Cyclone cannot serve is refused before any writer exists
// (with 1e-300 s the bridge's destruction never returned).
TEST_F(Bridge, ADeadlineNearZeroOrHugeIsRefused) {
  for (const double d : {1e-300, 1e-4, -1.0, 1e300, std::numeric_limits<double>::quiet_NaN()}) {
    BridgeSettings s = settings();
    s.stats_deadline_s = d;
    try {
      DdsBridge bridge(participant_, *channels_, s);
      ADD_FAILURE() << "deadline " << d << " accepted";
    } catch (const core::InputError& e) {
      EXPECT_THAT(e.what(),
                  ::testing::HasSubstr("DDS bridge: stats_deadline_s: expected 0 (the topic's own) or "
                                       "a deadline in [0.001, 86400] s"));
    }
  }
  BridgeSettings s = settings();
  s.state_deadline_s = 1e-300;
  EXPECT_THROW({ DdsBridge b(participant_, *channels_, s); }, core::InputError);
  s.state_deadline_s = 0.001;  // 10 periods at 10 kHz
  s.stats_deadline_s = 3.0 * 3600.0;
  EXPECT_NO_THROW({ DdsBridge b(participant_, *channels_, s); });
}

TEST_F(Bridge, DestroyingAnUnstartedBridgeIsFine) {
  DdsBridge bridge(participant_, *channels_, settings());
  EXPECT_FALSE(bridge.running());
}

TEST(Wakeup, NotifyWakesAWaiterAndTimeoutBoundsTheWait) {
  Wakeup w;
  const std::uint32_t seen = w.sequence();
  std::thread t([&] { w.wait_for(seen, 10s); });
  std::this_thread::sleep_for(20ms);
  w.notify();
  t.join();  // would take 10 s without the wake
  EXPECT_NE(w.sequence(), seen);
  const auto t0 = std::chrono::steady_clock::now();
  w.wait_for(w.sequence(), 10ms);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 5ms);
}

}  // namespace
}  // namespace softgrasp::dds
