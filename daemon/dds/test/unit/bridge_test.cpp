// DdsBridge: the publisher thread drains the loop's queues in order; the
// command thread hands goals and commands to the loop's slots; stop() joins.

#include "softgrasp/dds/bridge.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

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
  EXPECT_TRUE(channels_->tissue_state.try_pop(*out) == false);  // drained
  bridge.stop();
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

TEST_F(Bridge, CommandsAndGoalsReachTheSlots) {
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
  ASSERT_TRUE(eventually([&] { return channels_->goal.sequence() != 0; }));
  auto got = std::make_unique<messages::Goal>();
  ASSERT_TRUE(channels_->goal.read(*got));
  EXPECT_EQ(got->request_id, 78u);
  EXPECT_EQ(got->key_point_count, 4u);
  EXPECT_DOUBLE_EQ(got->key_point_target_m[3].z, 0.02);
  bridge.stop();
  EXPECT_EQ(bridge.counters().commands.load(), 1u);
  EXPECT_EQ(bridge.counters().goals.load(), 1u);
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
