// messages:: <-> idl C types, both directions, bounds respected.

#include "softgrasp/dds/conversions.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <vector>

#include "support/dds_test_helpers.hpp"

namespace softgrasp::dds {
namespace {

using test::set_text;
using test::text;

TEST(Conversions, TissueStateRoundTrip) {
  auto in = std::make_unique<messages::TissueState>();
  in->time_ns = 123456789;
  in->step = 77;
  in->mode = messages::Mode::kManipulating;
  in->feature_count = 5;
  for (std::uint32_t i = 0; i < 5; ++i) {
    in->feature_positions_m[i] = {0.1 * i, -0.2 * i, 0.3};
    in->feature_targets_m[i] = {0.5, 0.01 * i, -1.0 * i};
  }
  in->feature_error_m = 0.0021;
  in->shape_error_m2 = 3.5e-6;
  in->chamfer_m = 0.004;
  in->arm_count = 2;
  in->grasp_nodes = {11, 22};
  in->last_command_m[1] = {1, 2, 3};
  in->compliance_age_s = 0.25;

  auto wire = std::make_unique<TissueStateWire>();
  EXPECT_TRUE(to_wire(*in, *wire));
  EXPECT_EQ(wire->sample.feature_positions_m._length, 5u);
  EXPECT_EQ(wire->sample.feature_positions_m._buffer, wire->positions.data());
  EXPECT_FALSE(wire->sample.feature_positions_m._release);

  auto out = std::make_unique<messages::TissueState>();
  EXPECT_TRUE(from_wire(wire->sample, *out));
  EXPECT_EQ(out->time_ns, in->time_ns);
  EXPECT_EQ(out->step, 77u);
  EXPECT_EQ(out->mode, messages::Mode::kManipulating);
  ASSERT_EQ(out->feature_count, 5u);
  EXPECT_DOUBLE_EQ(out->feature_positions_m[4].y, -0.8);
  EXPECT_DOUBLE_EQ(out->feature_targets_m[3].z, -3.0);
  EXPECT_DOUBLE_EQ(out->shape_error_m2, 3.5e-6);
  EXPECT_EQ(out->arm_count, 2u);
  EXPECT_EQ(out->grasp_nodes[1], 22u);
  EXPECT_DOUBLE_EQ(out->last_command_m[1].z, 3.0);
  EXPECT_DOUBLE_EQ(out->compliance_age_s, 0.25);
}

TEST(Conversions, OutboundCountsAboveTheBoundsAreClamped) {
  auto in = std::make_unique<messages::TissueState>();
  in->feature_count = messages::kMaxFeatures + 50;
  in->arm_count = 7;
  auto wire = std::make_unique<TissueStateWire>();
  EXPECT_FALSE(to_wire(*in, *wire));
  EXPECT_EQ(wire->sample.feature_positions_m._length, messages::kMaxFeatures);
  EXPECT_EQ(wire->sample.grasp_nodes._length, messages::kMaxArms);
}

TEST(Conversions, InboundSequencesLongerThanTheBoundAreCut) {
  // A foreign writer with other bounds: 200 features (our bound 128).
  std::vector<softgrasp_msg_Vec3> many(200, softgrasp_msg_Vec3{1.0, 2.0, 3.0});
  softgrasp_msg_TissueState c{};
  c.feature_positions_m = {200, 200, many.data(), false};
  c.feature_targets_m = {200, 200, many.data(), false};
  auto out = std::make_unique<messages::TissueState>();
  EXPECT_FALSE(from_wire(c, *out));
  EXPECT_EQ(out->feature_count, messages::kMaxFeatures);
  EXPECT_DOUBLE_EQ(out->feature_targets_m[messages::kMaxFeatures - 1].z, 3.0);
}

TEST(Conversions, MismatchedFeatureSequencesAreReported) {
  std::vector<softgrasp_msg_Vec3> a(4), b(3);
  softgrasp_msg_TissueState c{};
  c.feature_positions_m = {4, 4, a.data(), false};
  c.feature_targets_m = {3, 3, b.data(), false};
  auto out = std::make_unique<messages::TissueState>();
  EXPECT_FALSE(from_wire(c, *out));
  EXPECT_EQ(out->feature_count, 3u);
}

TEST(Conversions, GraspPlanRoundTrip) {
  auto in = std::make_unique<messages::GraspPlan>();
  in->time_ns = 5;
  in->request_id = 9;
  set_text(in->method, "sparse");
  in->arm_count = 2;
  in->chosen_nodes = {3, 4};
  in->ranking_count = messages::kMaxRanking;
  for (std::uint32_t r = 0; r < in->ranking_count; ++r) {
    in->ranking[r].nodes = {r, r + 1000};
    in->ranking[r].predicted_error = 1e-3 * r;
  }
  in->compliance_ms = 12.5;
  in->selection_ms = 3.25;
  in->total_ms = 16.0;
  auto wire = std::make_unique<GraspPlanWire>();
  EXPECT_TRUE(to_wire(*in, *wire));
  auto out = std::make_unique<messages::GraspPlan>();
  EXPECT_TRUE(from_wire(wire->sample, *out));
  EXPECT_EQ(out->request_id, 9u);
  EXPECT_EQ(text(out->method), "sparse");
  EXPECT_EQ(out->chosen_nodes[1], 4u);
  ASSERT_EQ(out->ranking_count, messages::kMaxRanking);
  EXPECT_EQ(out->ranking[255].nodes[1], 1255u);
  EXPECT_DOUBLE_EQ(out->ranking[100].predicted_error, 0.1);
  EXPECT_DOUBLE_EQ(out->total_ms, 16.0);
}

TEST(Conversions, GoalRoundTripWithCloud) {
  auto in = std::make_unique<messages::Goal>();
  in->request_id = 3;
  in->arm_count = 2;
  set_text(in->method, "paper");
  in->cloud_count = messages::kMaxGoalPoints;
  for (std::uint32_t i = 0; i < in->cloud_count; ++i) in->cloud[i] = {0.001F * i, 0.5F, -0.25F};
  in->key_point_count = 2;
  in->key_point_current_m[1] = {1, 1, 1};
  in->key_point_target_m[1] = {2, 2, 2};
  auto wire = std::make_unique<GoalWire>();
  EXPECT_TRUE(to_wire(*in, *wire));
  auto out = std::make_unique<messages::Goal>();
  EXPECT_TRUE(from_wire(wire->sample, *out));
  EXPECT_EQ(out->arm_count, 2u);
  EXPECT_EQ(text(out->method), "paper");
  ASSERT_EQ(out->cloud_count, messages::kMaxGoalPoints);
  EXPECT_FLOAT_EQ(out->cloud[4095].x_m, 0.001F * 4095);
  ASSERT_EQ(out->key_point_count, 2u);
  EXPECT_DOUBLE_EQ(out->key_point_target_m[1].y, 2.0);
}

TEST(Conversions, GoalProblemsNameTheFieldAndIndex) {
  auto goal = std::make_unique<messages::Goal>();
  goal->key_point_count = 5;
  goal->cloud_count = 20;
  EXPECT_EQ(goal_problem(*goal), "");
  goal->key_point_target_m[3].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(goal_problem(*goal), "key_point_target_m[3].y is NaN");
  goal->key_point_current_m[0].z = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(goal_problem(*goal), "key_point_current_m[0].z is -inf");
  goal = std::make_unique<messages::Goal>();
  goal->cloud_count = 20;
  goal->cloud[17].x_m = std::numeric_limits<float>::infinity();
  EXPECT_EQ(goal_problem(*goal), "cloud[17].x is inf");
  // Beyond the counts nothing is looked at.
  goal->cloud_count = 17;
  goal->key_point_target_m[5].x = std::numeric_limits<double>::quiet_NaN();
  goal->key_point_count = 5;
  EXPECT_EQ(goal_problem(*goal), "");
  // Counts above the bounds are named, not read past.
  goal->key_point_count = messages::kMaxFeatures + 1;
  EXPECT_EQ(goal_problem(*goal), "129 key points, more than the 128 a goal carries");
}

TEST(Conversions, GoalProblemsOfAReceivedSample) {
  auto in = std::make_unique<messages::Goal>();
  in->key_point_count = 4;
  in->key_point_target_m[3].y = std::numeric_limits<double>::quiet_NaN();
  auto wire = std::make_unique<GoalWire>();
  EXPECT_TRUE(to_wire(*in, *wire));
  auto out = std::make_unique<messages::Goal>();
  EXPECT_TRUE(from_wire(wire->sample, *out));
  EXPECT_EQ(goal_problem(*out), "key_point_target_m[3].y is NaN");
}

TEST(Conversions, SmallTopicsRoundTrip) {
  messages::ModeTransition t;
  t.time_ns = 1;
  t.from = messages::Mode::kApproaching;
  t.to = messages::Mode::kFault;
  set_text(t.reason, "arm fault 0x4");
  ModeTransitionWire tw;
  ASSERT_TRUE(to_wire(t, tw));
  messages::ModeTransition t2;
  ASSERT_TRUE(from_wire(tw.sample, t2));
  EXPECT_EQ(t2.from, messages::Mode::kApproaching);
  EXPECT_EQ(t2.to, messages::Mode::kFault);
  EXPECT_EQ(text(t2.reason), "arm fault 0x4");

  messages::LoopStatistics s;
  s.overruns = 4;
  s.lateness_p99_s = 7e-5;
  LoopStatisticsWire sw;
  ASSERT_TRUE(to_wire(s, sw));
  messages::LoopStatistics s2;
  ASSERT_TRUE(from_wire(sw.sample, s2));
  EXPECT_EQ(s2.overruns, 4u);
  EXPECT_DOUBLE_EQ(s2.lateness_p99_s, 7e-5);

  messages::Health h;
  set_text(h.component, "arm0");
  h.state = messages::HealthState::kStale;
  h.fault_codes = 0x81;
  set_text(h.text, "no heartbeat");
  HealthWire hw;
  ASSERT_TRUE(to_wire(h, hw));
  messages::Health h2;
  ASSERT_TRUE(from_wire(hw.sample, h2));
  EXPECT_EQ(text(h2.component), "arm0");
  EXPECT_EQ(h2.state, messages::HealthState::kStale);
  EXPECT_EQ(h2.fault_codes, 0x81u);

  messages::Command c;
  c.request_id = 99;
  c.kind = messages::CommandKind::kReset;
  CommandWire cw;
  ASSERT_TRUE(to_wire(c, cw));
  messages::Command c2;
  ASSERT_TRUE(from_wire(cw.sample, c2));
  EXPECT_EQ(c2.request_id, 99u);
  EXPECT_EQ(c2.kind, messages::CommandKind::kReset);

  messages::CommandReply r;
  r.request_id = 99;
  r.accepted = true;
  set_text(r.reason, "reset");
  CommandReplyWire rw;
  ASSERT_TRUE(to_wire(r, rw));
  messages::CommandReply r2;
  ASSERT_TRUE(from_wire(rw.sample, r2));
  EXPECT_TRUE(r2.accepted);
  EXPECT_EQ(text(r2.reason), "reset");
}

TEST(Conversions, TextIsAlwaysTerminated) {
  messages::Health h;
  h.component.chars.fill('x');  // no NUL anywhere
  HealthWire hw;
  (void)to_wire(h, hw);
  EXPECT_EQ(hw.sample.component[sizeof(hw.sample.component) - 1], '\0');
  EXPECT_EQ(std::string(hw.sample.component).size(), messages::kMaxTextLength - 1);
}

TEST(Conversions, EnumsOutOfRangeAreReported) {
  softgrasp_msg_Command c{};
  c.request_id = 1;
  c.kind = static_cast<softgrasp_msg_CommandKind>(42);
  messages::Command out;
  EXPECT_FALSE(from_wire(c, out));
  EXPECT_EQ(out.kind, messages::CommandKind::kAbort);

  softgrasp_msg_TissueState s{};
  s.mode = static_cast<softgrasp_msg_Mode>(99);
  auto state = std::make_unique<messages::TissueState>();
  EXPECT_FALSE(from_wire(s, *state));
  EXPECT_EQ(state->mode, messages::Mode::kFault);
}

}  // namespace
}  // namespace softgrasp::dds
