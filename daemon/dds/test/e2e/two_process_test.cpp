// Two processes over the loopback config: a peer publishes (plan, health:
// transient local; state: best effort) and this test subscribes, joining
// late; and the fake-daemon peer answers commands over its DdsBridge.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>

#include "softgrasp/dds/endpoint.hpp"
#include "support/child_process.hpp"
#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;
using test::text;

TEST(TwoProcess, LateJoinerGetsThePeersPlanAndHealthThenStatesInOrder) {
  const std::string prefix = test::unique_prefix();
  ChildProcess peer({DDS_TEST_PEER, "publish", test::loopback_config(), prefix, "200"});
  ASSERT_TRUE(peer.started());
  ASSERT_TRUE(peer.wait_for_output("ready", 20s)) << peer.output();

  // Joining after the peer wrote plan and health.
  Participant participant({test::loopback_config(), 0});
  Reader<GraspPlanTopic> plans(participant, prefix);
  Reader<HealthTopic> health(participant, prefix);
  TopicQos deep = topic_qos(TopicId::kTissueState);
  deep.history_depth = 256;
  Reader<TissueStateTopic> states(participant, prefix, deep);

  auto plan = std::make_unique<messages::GraspPlan>();
  ASSERT_EQ(plans.take_within(*plan, 20s), TakeResult::kSample);
  EXPECT_EQ(plan->request_id, 42u);
  EXPECT_EQ(text(plan->method), "exact");
  EXPECT_EQ(plan->ranking_count, 3u);
  EXPECT_EQ(plan->ranking[2].nodes[0], 1236u);
  messages::Health h;
  ASSERT_EQ(health.take_within(h, 20s), TakeResult::kSample);
  EXPECT_EQ(text(h.component), "peer");
  EXPECT_EQ(h.state, messages::HealthState::kWarning);

  // Best effort across processes on loopback: expect most, in order.
  std::vector<std::uint64_t> steps;
  auto s = std::make_unique<messages::TissueState>();
  while (states.take_within(*s, 3s) == TakeResult::kSample) {
    steps.push_back(s->step);
    if (s->step == 200) break;
  }
  ASSERT_FALSE(steps.empty());
  for (std::size_t i = 1; i < steps.size(); ++i) EXPECT_LT(steps[i - 1], steps[i]);
  EXPECT_GE(steps.size(), 100u) << "more than half lost on loopback";
  EXPECT_DOUBLE_EQ(s->feature_positions_m[1].z, 0.001 * static_cast<double>(s->step));

  peer.terminate();
  EXPECT_EQ(peer.wait_exit(10s), 0);
}

TEST(TwoProcess, FakeDaemonAnswersCommandsThroughItsBridge) {
  const std::string prefix = test::unique_prefix();
  ChildProcess daemon({DDS_TEST_PEER, "fake-daemon", test::loopback_config(), prefix, "30"});
  ASSERT_TRUE(daemon.wait_for_output("ready", 20s)) << daemon.output();

  Participant participant({test::loopback_config(), 0});
  Writer<CommandTopic> commands(participant, prefix);
  Reader<CommandReplyTopic> replies(participant, prefix);
  Reader<HealthTopic> health(participant, prefix);
  ASSERT_TRUE(commands.wait_for_readers(1, 20s));
  ASSERT_TRUE(replies.wait_for_writers(1, 20s));

  messages::Command c;
  c.request_id = 1001;
  c.kind = messages::CommandKind::kPause;
  ASSERT_EQ(commands.write(c), DDS_RETCODE_OK);
  messages::CommandReply r;
  bool found = false;
  while (!found && replies.take_within(r, 10s) == TakeResult::kSample) found = r.request_id == 1001;
  ASSERT_TRUE(found);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(text(r.reason), "pause accepted");
  EXPECT_TRUE(daemon.wait_for_output("command id=1001 kind=pause", 10s));

  c.request_id = 1002;
  c.kind = messages::CommandKind::kResume;
  ASSERT_EQ(commands.write(c), DDS_RETCODE_OK);
  found = false;
  while (!found && replies.take_within(r, 10s) == TakeResult::kSample) found = r.request_id == 1002;
  ASSERT_TRUE(found);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(text(r.reason), "not paused");

  messages::Health h;
  ASSERT_EQ(health.take_within(h, 10s), TakeResult::kSample);
  EXPECT_EQ(text(h.component), "softgraspd");

  daemon.terminate();
  EXPECT_EQ(daemon.wait_exit(10s), 0);
}

}  // namespace
}  // namespace softgrasp::dds
