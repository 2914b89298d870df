// No heap allocation in ControlCycle::step() after setup: 1000 ticks in
// manipulating mode, synchronous (refactorisation in the tick) and
// asynchronous (snapshots computed by the updater between ticks and
// swapped in), with holds and their transition texts in between.

#include <gtest/gtest.h>

#include "loop_test_support.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::loop {
namespace {

using messages::Mode;
using test::FakeCell;

// Ticks the cell with only step() under the counter (the harness's own
// bookkeeping allocates; it is not the loop).
std::size_t counted_ticks(FakeCell& cell, int ticks, ComplianceUpdater* updater) {
  std::size_t allocations = 0;
  for (int k = 0; k < ticks; ++k) {
    cell.now_ns += cell.period_ns;
    cell.obs.capture_time_ns = cell.now_ns;
    cell.obs.frame_id = ++cell.frame;
    cell.arm.time_ns = cell.now_ns;
    cell.in.now_ns = cell.now_ns;
    // A short camera outage every 200 ticks: hold, then resume (texts).
    cell.in.observation_status = (k % 200) < 5 && k > 0 ? InputStatus::kStale : InputStatus::kFresh;
    {
      softgrasp::test_support::AllocationCounter counter;
      cell.cycle.step(cell.in, *cell.out);
      allocations += counter.allocations();
    }
    cell.follow();
    if (updater != nullptr && k % 7 == 0) (void)updater->run_once();
  }
  return allocations;
}

TEST(CycleAllocation, SynchronousUpdateEveryTickAllocatesNothing) {
  CycleConfig config = test::quick_config();
  config.sync_every_ticks = 1;
  config.control.stall_window_s = 100.0;
  FakeCell cell(config);
  cell.to_manipulating({0.0, 0.0, 0.02});
  cell.tick();  // (the harness fills cell.in)
  const std::uint64_t updates = cell.cycle.counters().compliance_updates;
  EXPECT_EQ(counted_ticks(cell, 1000, nullptr), 0u);
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
  EXPECT_GE(cell.cycle.counters().compliance_updates - updates, 900u);
  EXPECT_GT(cell.cycle.counters().hold_observation, 0u);
}

TEST(CycleAllocation, AsynchronousSnapshotSwapsAllocateNothing) {
  CycleConfig config = test::quick_config();
  config.compliance = ComplianceMode::kAsynchronous;
  config.max_compliance_age_s = 1.0;
  config.control.stall_window_s = 100.0;
  FakeCell cell(config);
  ComplianceUpdater updater(cell.cycle.compliance_link());
  cell.to_manipulating({0.0, 0.0, 0.02});
  cell.tick();
  const std::uint64_t swaps = cell.cycle.counters().compliance_swaps;
  const std::uint64_t serial = cell.cycle.snapshot_serial();
  EXPECT_EQ(counted_ticks(cell, 1000, &updater), 0u);
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
  EXPECT_GE(cell.cycle.counters().compliance_swaps - swaps, 100u);
  EXPECT_GT(cell.cycle.snapshot_serial(), serial);
  EXPECT_GT(updater.published(), 100u);
}

TEST(CycleAllocation, EveryModeTransitionAndCommandAllocatesNothing) {
  // The whole path with its reason texts: goal, plan, start, approach,
  // grasp, pause/resume, hold, converged, reset, a refused command, abort.
  FakeCell cell;
  cell.to_manipulating();
  cell.send(messages::CommandKind::kPause);
  cell.tick();
  cell.send(messages::CommandKind::kResume);
  cell.tick();
  cell.camera_live = false;
  for (int k = 0; k < 60; ++k) cell.tick();
  cell.camera_live = true;
  for (int i = 0; i < cell.cycle.num_features(); ++i) {
    const fem::Index node = cell.scene.feature_nodes[static_cast<std::size_t>(i)];
    cell.world.col(node) = cell.scene.mesh.nodes.col(node) + Eigen::Vector3d(0.0, 0.0, 0.005);
  }
  ASSERT_TRUE(cell.run_until(Mode::kConverged, 5));
  cell.send(messages::CommandKind::kResume);  // refused
  cell.tick();
  cell.send(messages::CommandKind::kReset);
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kIdle);
  cell.send(messages::CommandKind::kAbort);
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kFault);
  EXPECT_GE(cell.transitions.size(), 10u);
  EXPECT_EQ(cell.step_allocations, 0u);
}

TEST(CycleAllocation, TheCounterCounts) {
  softgrasp::test_support::AllocationCounter counter;
  std::vector<double> v(10);
  EXPECT_GT(counter.allocations(), 0u);
}

}  // namespace
}  // namespace softgrasp::loop
