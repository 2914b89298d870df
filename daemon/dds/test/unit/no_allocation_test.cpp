// The loop's side of the bridge (push + notify) and the conversions on the
// publisher/command threads allocate nothing after setup (counted).

#include <gtest/gtest.h>

#include <memory>

#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/dds/conversions.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::dds {
namespace {

TEST(NoAllocation, ConversionsBothWays) {
  auto state = std::make_unique<messages::TissueState>();
  state->feature_count = messages::kMaxFeatures;
  state->arm_count = 2;
  auto plan = std::make_unique<messages::GraspPlan>();
  plan->ranking_count = messages::kMaxRanking;
  plan->arm_count = 2;
  auto goal = std::make_unique<messages::Goal>();
  goal->cloud_count = messages::kMaxGoalPoints;
  auto state_wire = std::make_unique<TissueStateWire>();
  auto plan_wire = std::make_unique<GraspPlanWire>();
  auto goal_wire = std::make_unique<GoalWire>();
  auto state_out = std::make_unique<messages::TissueState>();
  auto plan_out = std::make_unique<messages::GraspPlan>();
  auto goal_out = std::make_unique<messages::Goal>();
  messages::Health health;
  HealthWire health_wire;
  messages::Command command;
  CommandWire command_wire;

  const softgrasp::test_support::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    state->step = static_cast<std::uint64_t>(i);
    EXPECT_TRUE(to_wire(*state, *state_wire));
    EXPECT_TRUE(from_wire(state_wire->sample, *state_out));
    EXPECT_TRUE(to_wire(*plan, *plan_wire));
    EXPECT_TRUE(from_wire(plan_wire->sample, *plan_out));
    EXPECT_TRUE(to_wire(*goal, *goal_wire));
    EXPECT_TRUE(from_wire(goal_wire->sample, *goal_out));
    EXPECT_TRUE(to_wire(health, health_wire));
    EXPECT_TRUE(from_wire(command_wire.sample, command));
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(state_out->step, 9u);
}

TEST(NoAllocation, LoopSidePushAndNotify) {
  auto channels = std::make_unique<BridgeChannels>();
  auto state = std::make_unique<messages::TissueState>();
  messages::ModeTransition transition;
  messages::LoopStatistics stats;
  auto goal = std::make_unique<messages::Goal>();
  messages::Command command;

  const softgrasp::test_support::AllocationCounter counter;
  int pushed = 0;
  for (int i = 0; i < 100; ++i) {  // past capacity: drop-newest, still no allocation
    state->step = static_cast<std::uint64_t>(i);
    pushed += channels->tissue_state.try_push(*state) ? 1 : 0;
    (void)channels->transitions.try_push(transition);
    (void)channels->loop_stats.try_push(stats);
    channels->wakeup.notify();
    (void)channels->goals.try_pop(*goal);
    (void)channels->command.read(command);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  constexpr int kCapacity = static_cast<int>(messages::kTissueStateQueueCapacity);
  static_assert(kCapacity < 100, "the loop above must go past the capacity");
  EXPECT_EQ(pushed, kCapacity);
  EXPECT_EQ(channels->tissue_state.dropped(), static_cast<std::uint64_t>(100 - kCapacity));
}

}  // namespace
}  // namespace softgrasp::dds
