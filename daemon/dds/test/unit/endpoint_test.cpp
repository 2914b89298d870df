// Writer/Reader per topic in one process: round trips, QoS behaviour
// (transient-local late joiners, deadline missed, liveliness).

#include "softgrasp/dds/endpoint.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <thread>

#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using namespace std::chrono_literals;
using test::set_text;
using test::text;

class Endpoints : public ::testing::Test {
 protected:
  Participant participant_{{test::loopback_config(), 0}};
  std::string prefix_ = test::unique_prefix();
};

// Writes until the reader has a sample (a best-effort first sample can
// race the match), bounded.
template <class Topic>
bool deliver(Writer<Topic>& w, Reader<Topic>& r, const typename Topic::Sample& in,
             typename Topic::Sample& out) {
  if (!w.wait_for_readers(1, 10s) || !r.wait_for_writers(1, 10s)) return false;
  for (int attempt = 0; attempt < 50; ++attempt) {
    if (w.write(in) != DDS_RETCODE_OK) return false;
    if (r.take_within(out, 100ms) == TakeResult::kSample) return true;
  }
  return false;
}

TEST_F(Endpoints, TissueStateRoundTrip) {
  Writer<TissueStateTopic> w(participant_, prefix_);
  Reader<TissueStateTopic> r(participant_, prefix_);
  auto in = std::make_unique<messages::TissueState>();
  in->step = 5;
  in->mode = messages::Mode::kConverged;
  in->feature_count = 3;
  in->feature_targets_m[2] = {0.1, 0.2, 0.3};
  in->arm_count = 1;
  in->grasp_nodes[0] = 812;
  auto out = std::make_unique<messages::TissueState>();
  ASSERT_TRUE(deliver(w, r, *in, *out));
  EXPECT_EQ(out->step, 5u);
  EXPECT_EQ(out->mode, messages::Mode::kConverged);
  EXPECT_EQ(out->feature_count, 3u);
  EXPECT_DOUBLE_EQ(out->feature_targets_m[2].z, 0.3);
  EXPECT_EQ(out->grasp_nodes[0], 812u);
  EXPECT_EQ(r.truncated(), 0u);
}

TEST_F(Endpoints, ModeTransitionRoundTrip) {
  Writer<ModeTransitionTopic> w(participant_, prefix_);
  Reader<ModeTransitionTopic> r(participant_, prefix_);
  messages::ModeTransition in, out;
  in.from = messages::Mode::kManipulating;
  in.to = messages::Mode::kStalled;
  set_text(in.reason, "e_f not decreasing over 2 s");
  ASSERT_TRUE(deliver(w, r, in, out));
  EXPECT_EQ(out.to, messages::Mode::kStalled);
  EXPECT_EQ(text(out.reason), "e_f not decreasing over 2 s");
}

TEST_F(Endpoints, GraspPlanRoundTrip) {
  Writer<GraspPlanTopic> w(participant_, prefix_);
  Reader<GraspPlanTopic> r(participant_, prefix_);
  auto in = std::make_unique<messages::GraspPlan>();
  in->request_id = 17;
  in->arm_count = 2;
  in->chosen_nodes = {10, 20};
  in->ranking_count = 190;
  in->ranking[189].nodes = {1, 2};
  in->ranking[189].predicted_error = 0.5;
  auto out = std::make_unique<messages::GraspPlan>();
  ASSERT_TRUE(deliver(w, r, *in, *out));
  EXPECT_EQ(out->request_id, 17u);
  EXPECT_EQ(out->ranking_count, 190u);
  EXPECT_EQ(out->ranking[189].nodes[1], 2u);
  EXPECT_DOUBLE_EQ(out->ranking[189].predicted_error, 0.5);
}

TEST_F(Endpoints, LoopStatisticsRoundTrip) {
  Writer<LoopStatisticsTopic> w(participant_, prefix_);
  Reader<LoopStatisticsTopic> r(participant_, prefix_);
  messages::LoopStatistics in, out;
  in.steps = 1000;
  in.overruns = 2;
  in.exec_p99_s = 4e-4;
  ASSERT_TRUE(deliver(w, r, in, out));
  EXPECT_EQ(out.steps, 1000u);
  EXPECT_EQ(out.overruns, 2u);
  EXPECT_DOUBLE_EQ(out.exec_p99_s, 4e-4);
}

TEST_F(Endpoints, HealthRoundTrip) {
  Writer<HealthTopic> w(participant_, prefix_);
  Reader<HealthTopic> r(participant_, prefix_);
  messages::Health in, out;
  set_text(in.component, "camera");
  in.state = messages::HealthState::kError;
  in.fault_codes = 3;
  ASSERT_TRUE(deliver(w, r, in, out));
  EXPECT_EQ(text(out.component), "camera");
  EXPECT_EQ(out.state, messages::HealthState::kError);
  EXPECT_EQ(out.fault_codes, 3u);
}

TEST_F(Endpoints, GoalRoundTrip) {
  Writer<GoalTopic> w(participant_, prefix_);
  Reader<GoalTopic> r(participant_, prefix_);
  auto in = std::make_unique<messages::Goal>();
  in->request_id = 8;
  in->cloud_count = messages::kMaxGoalPoints;  // the largest sample: ~55 KB, fragmented
  in->cloud[4000] = {0.1F, 0.2F, 0.3F};
  auto out = std::make_unique<messages::Goal>();
  ASSERT_TRUE(deliver(w, r, *in, *out));
  EXPECT_EQ(out->request_id, 8u);
  ASSERT_EQ(out->cloud_count, messages::kMaxGoalPoints);
  EXPECT_FLOAT_EQ(out->cloud[4000].z_m, 0.3F);
}

TEST_F(Endpoints, CommandAndReplyRoundTrip) {
  Writer<CommandTopic> cw(participant_, prefix_);
  Reader<CommandTopic> cr(participant_, prefix_);
  messages::Command c, c2;
  c.request_id = 4;
  c.kind = messages::CommandKind::kPause;
  ASSERT_TRUE(deliver(cw, cr, c, c2));
  EXPECT_EQ(c2.kind, messages::CommandKind::kPause);

  Writer<CommandReplyTopic> rw(participant_, prefix_);
  Reader<CommandReplyTopic> rr(participant_, prefix_);
  messages::CommandReply r, r2;
  r.request_id = 4;
  r.accepted = false;
  set_text(r.reason, "not manipulating");
  ASSERT_TRUE(deliver(rw, rr, r, r2));
  EXPECT_EQ(r2.request_id, 4u);
  EXPECT_FALSE(r2.accepted);
  EXPECT_EQ(text(r2.reason), "not manipulating");
}

// Reliable + transient local: a reader created after the write still gets
// the latest plan, each component's latest health and the last replies.
TEST_F(Endpoints, LateJoinerGetsPlanHealthAndReply) {
  Writer<GraspPlanTopic> pw(participant_, prefix_);
  Writer<HealthTopic> hw(participant_, prefix_);
  Writer<CommandReplyTopic> rw(participant_, prefix_);
  auto plan = std::make_unique<messages::GraspPlan>();
  for (std::uint64_t id : {1u, 2u}) {  // keep-last-1: only the second survives
    plan->request_id = id;
    ASSERT_EQ(pw.write(*plan), DDS_RETCODE_OK);
  }
  messages::Health h;
  set_text(h.component, "loop");
  h.state = messages::HealthState::kWarning;
  ASSERT_EQ(hw.write(h), DDS_RETCODE_OK);
  set_text(h.component, "arm0");
  h.state = messages::HealthState::kOk;
  ASSERT_EQ(hw.write(h), DDS_RETCODE_OK);
  messages::CommandReply reply;
  reply.request_id = 33;
  reply.accepted = true;
  ASSERT_EQ(rw.write(reply), DDS_RETCODE_OK);

  Reader<GraspPlanTopic> pr(participant_, prefix_);
  Reader<HealthTopic> hr(participant_, prefix_);
  Reader<CommandReplyTopic> rr(participant_, prefix_);
  auto got_plan = std::make_unique<messages::GraspPlan>();
  ASSERT_EQ(pr.take_within(*got_plan, 5s), TakeResult::kSample);
  EXPECT_EQ(got_plan->request_id, 2u);
  EXPECT_EQ(pr.take(*got_plan), TakeResult::kNone);

  std::set<std::string> components;
  messages::Health got_h;
  while (components.size() < 2 && hr.take_within(got_h, 5s) == TakeResult::kSample) {
    components.insert(text(got_h.component));
  }
  EXPECT_EQ(components, (std::set<std::string>{"arm0", "loop"}));

  messages::CommandReply got_r;
  ASSERT_EQ(rr.take_within(got_r, 5s), TakeResult::kSample);
  EXPECT_EQ(got_r.request_id, 33u);
  EXPECT_TRUE(got_r.accepted);
}

// The periodic state topic carries a deadline: a writer that goes quiet is
// seen as requested-deadline-missed on the reader.
TEST_F(Endpoints, DeadlineMissedIsCountedOnTheStateTopic) {
  TopicQos qos = topic_qos(TopicId::kTissueState);
  qos.deadline_s = 0.02;
  Writer<TissueStateTopic> w(participant_, prefix_, qos);
  Reader<TissueStateTopic> r(participant_, prefix_, qos);
  auto s = std::make_unique<messages::TissueState>();
  auto out = std::make_unique<messages::TissueState>();
  ASSERT_TRUE(deliver(w, r, *s, *out));
  const std::uint32_t before = r.deadline_missed_total();
  // Quiet for 10 deadlines; bounded wait for the count to rise.
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (r.deadline_missed_total() <= before && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_GT(r.deadline_missed_total(), before);
}

TEST_F(Endpoints, HealthWriterIsAliveWhileItExists) {
  auto w = std::make_unique<Writer<HealthTopic>>(participant_, prefix_);
  Reader<HealthTopic> r(participant_, prefix_);
  ASSERT_TRUE(r.wait_for_writers(1, 10s));
  messages::Health h;
  set_text(h.component, "softgraspd");
  ASSERT_EQ(w->write(h), DDS_RETCODE_OK);
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (r.alive_writers() == 0 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(r.alive_writers(), 1u);
  w.reset();
  const auto until2 = std::chrono::steady_clock::now() + 5s;
  while (r.alive_writers() != 0 && std::chrono::steady_clock::now() < until2)
    std::this_thread::sleep_for(5ms);
  EXPECT_EQ(r.alive_writers(), 0u);
}

TEST_F(Endpoints, DifferentPrefixesDoNotCrossTalk) {
  Writer<CommandTopic> w(participant_, prefix_ + "_a");
  Reader<CommandTopic> r(participant_, prefix_ + "_b");
  messages::Command c;
  ASSERT_EQ(w.write(c), DDS_RETCODE_OK);
  EXPECT_EQ(r.take_within(c, 200ms), TakeResult::kNone);
  EXPECT_EQ(w.matched(), 0u);
}

}  // namespace
}  // namespace softgrasp::dds
