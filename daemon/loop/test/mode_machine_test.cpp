// The transition table, checked exhaustively: for every (mode, event) the
// expected next mode or "not allowed", written out independently here.

#include "softgrasp/loop/mode_machine.hpp"

#include <gtest/gtest.h>

#include <optional>

namespace softgrasp::loop {
namespace {

using M = messages::Mode;
constexpr std::optional<M> kNo = std::nullopt;

struct Row {
  Event event;
  std::optional<M> from_idle, from_planned, from_approaching, from_manipulating, from_converged, from_stalled,
      from_paused, from_fault;
};

// paused_from = kApproaching in this table (resume goes back there).
const Row kExpected[] = {
    {Event::kTaskReady, M::kPlanned, kNo, kNo, kNo, kNo, kNo, kNo, kNo},
    {Event::kStart, kNo, M::kApproaching, kNo, kNo, kNo, kNo, kNo, kNo},
    {Event::kGrasped, kNo, kNo, M::kManipulating, kNo, kNo, kNo, kNo, kNo},
    {Event::kConverged, kNo, kNo, kNo, M::kConverged, kNo, kNo, kNo, kNo},
    {Event::kStalled, kNo, kNo, kNo, M::kStalled, kNo, kNo, kNo, kNo},
    {Event::kPause, kNo, kNo, M::kPaused, M::kPaused, kNo, kNo, kNo, kNo},
    {Event::kResume, kNo, kNo, kNo, kNo, kNo, kNo, M::kApproaching, kNo},
    {Event::kStop, kNo, M::kIdle, M::kIdle, M::kIdle, M::kIdle, M::kIdle, M::kIdle, kNo},
    {Event::kReset, M::kIdle, M::kIdle, kNo, kNo, M::kIdle, M::kIdle, kNo, M::kIdle},
    {Event::kAbort, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, kNo},
    {Event::kFault, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, M::kFault, kNo},
};

TEST(ModeMachine, EveryModeAndEventAsDocumented) {
  const M modes[] = {M::kIdle,      M::kPlanned, M::kApproaching, M::kManipulating,
                     M::kConverged, M::kStalled, M::kPaused,      M::kFault};
  int checked = 0;
  for (const Row& r : kExpected) {
    const std::optional<M> expected[] = {r.from_idle,         r.from_planned,   r.from_approaching,
                                         r.from_manipulating, r.from_converged, r.from_stalled,
                                         r.from_paused,       r.from_fault};
    for (int m = 0; m < 8; ++m) {
      const std::optional<M> got = next_mode(modes[m], r.event, M::kApproaching);
      EXPECT_EQ(got, expected[m]) << "event " << to_string(r.event) << " from mode " << m;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 88);
}

TEST(ModeMachine, ResumeReturnsToTheModePausedFrom) {
  EXPECT_EQ(next_mode(M::kPaused, Event::kResume, M::kManipulating), M::kManipulating);
  EXPECT_EQ(next_mode(M::kPaused, Event::kResume, M::kApproaching), M::kApproaching);
}

TEST(ModeMachine, EngagedModes) {
  EXPECT_FALSE(is_engaged(M::kIdle));
  EXPECT_FALSE(is_engaged(M::kPlanned));
  EXPECT_FALSE(is_engaged(M::kFault));
  EXPECT_TRUE(is_engaged(M::kApproaching));
  EXPECT_TRUE(is_engaged(M::kManipulating));
  EXPECT_TRUE(is_engaged(M::kConverged));
  EXPECT_TRUE(is_engaged(M::kStalled));
  EXPECT_TRUE(is_engaged(M::kPaused));
}

TEST(ModeMachine, RaisesAllowedEventsWithTheirReasonAndNotesTheRest) {
  ModeMachine m;
  CycleOutputs out;
  EXPECT_FALSE(m.raise(Event::kStart, 1, out, "start %d", 1));  // not allowed in idle
  EXPECT_EQ(out.transition_count, 0u);
  EXPECT_EQ(m.changes(), 0u);
  ASSERT_TRUE(m.raise(Event::kTaskReady, 2, out, "goal %d ready", 7));
  ASSERT_TRUE(m.raise(Event::kStart, 3, out, "operator start"));
  ASSERT_TRUE(m.raise(Event::kGrasped, 4, out, "grasped"));
  EXPECT_EQ(m.mode(), M::kManipulating);
  EXPECT_TRUE(m.grasp_held());
  ASSERT_TRUE(m.raise(Event::kPause, 5, out, "pause"));
  EXPECT_EQ(m.paused_from(), M::kManipulating);
  EXPECT_TRUE(m.grasp_held());
  EXPECT_EQ(m.changes(), 4u);
  EXPECT_EQ(out.transition_count, 4u);
  EXPECT_EQ(out.transitions[0].from, M::kIdle);
  EXPECT_EQ(out.transitions[0].to, M::kPlanned);
  EXPECT_STREQ(out.transitions[0].reason.chars.data(), "goal 7 ready");
  // Records beyond kMaxTransitionsPerTick are dropped, the mode still changes.
  ASSERT_TRUE(m.raise(Event::kResume, 6, out, "resume"));
  m.note(6, out, "a note");
  EXPECT_EQ(out.transition_count, kMaxTransitionsPerTick);
  EXPECT_EQ(m.mode(), M::kManipulating);
  out.transition_count = 0;
  m.note(7, out, "hold: %s", "why");
  ASSERT_EQ(out.transition_count, 1u);
  EXPECT_EQ(out.transitions[0].from, M::kManipulating);
  EXPECT_EQ(out.transitions[0].to, M::kManipulating);
  EXPECT_STREQ(out.transitions[0].reason.chars.data(), "hold: why");
  EXPECT_EQ(m.changes(), 5u);
}

}  // namespace
}  // namespace softgrasp::loop

#include "softgrasp/core/error.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {
namespace {

TEST(CycleConfigFrom, TakesRateSafetyAndControlFromTheCell) {
  config::CellConfig cell;
  cell.loop_rate_hz = 1000.0;
  cell.safety.max_grasp_force_n = 2.5;
  cell.control.convergence_tolerance_m = 4e-4;
  const CycleConfig c = cycle_config_from(cell);
  EXPECT_DOUBLE_EQ(c.period_s, 1e-3);
  EXPECT_DOUBLE_EQ(c.safety.max_grasp_force_n, 2.5);
  EXPECT_DOUBLE_EQ(c.control.convergence_tolerance_m, 4e-4);
  EXPECT_EQ(c.compliance, ComplianceMode::kAsynchronous);
  cell.loop_rate_hz = 0.0;
  cell.source_file = "cell.yaml";
  EXPECT_THROW((void)cycle_config_from(cell), core::InputError);
}

}  // namespace
}  // namespace softgrasp::loop
