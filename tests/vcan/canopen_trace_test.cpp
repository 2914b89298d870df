// The arm scenario on the in-process VirtualBus, checked with the same
// expectations as the candump recording of the guest's vcan0 run
// (canopen_scenario.hpp): the master and the simulated drives put the same
// bytes on both backends.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "canopen_scenario.hpp"
#include "softgrasp/can/trace.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"

namespace softgrasp::canopen_vcan {
namespace {

// Bus time: every reading advances it by 1 us, so the master's blocking boot
// steps (which poll the clock) make progress; wait() jumps to the deadline.
std::int64_t g_now_ns = 0;
std::int64_t ticking_clock() noexcept { return g_now_ns += 1'000; }
void jump_to(can::CanChannel& /*channel*/, std::int64_t deadline_ns) {
  if (deadline_ns > g_now_ns) g_now_ns = deadline_ns;
}

/// One recorded run of the scenario on a virtual bus with the drives the responder runs.
struct VirtualRun {
  explicit VirtualRun(std::int64_t period_ns = kArmCyclePeriodNs) : bus(options()) {
    for (const canopen::NodeId id : kJoints) {
      canopen_sim::DriveConfig d;
      d.node_id = id;
      drives.push_back(std::make_unique<canopen_sim::SimulatedDrive>(d));
    }
    canopen_sim::GripperConfig g;
    g.drive.node_id = kGripper;
    drives.push_back(std::make_unique<canopen_sim::SimulatedGripper>(g));
    for (auto& d : drives) bus.attach(*d);
    bus.record_to(&trace);
    channel = bus.open_channel("arm");
    ScenarioTiming timing;
    timing.clock = &ticking_clock;
    timing.wait = &jump_to;
    timing.period_ns = period_ns;
    report = run_arm_scenario(*channel, timing, nullptr);
  }
  ~VirtualRun() {
    channel.reset();
    for (auto& d : drives) bus.detach(*d);
  }
  VirtualRun(const VirtualRun&) = delete;
  VirtualRun& operator=(const VirtualRun&) = delete;

  static can::VirtualBusOptions options() {
    g_now_ns = 1'000'000'000;
    can::VirtualBusOptions o;
    o.clock = &ticking_clock;
    return o;
  }

  std::vector<std::unique_ptr<canopen_sim::SimulatedDrive>> drives;
  std::vector<can::CanFrame> trace;
  can::VirtualBus bus;
  std::unique_ptr<can::CanChannel> channel;
  ScenarioReport report;
};

const VirtualRun& run() {
  static const VirtualRun r;
  return r;
}

std::string joined(const std::vector<std::string>& failures) {
  std::string text;
  for (const auto& f : failures) text += f + "\n";
  return text;
}

TEST(ArmScenarioVirtualBus, TheDrivesFollowTheMaster) {
  const ScenarioReport& r = run().report;
  EXPECT_TRUE(r.failures.empty()) << joined(r.failures);
  EXPECT_EQ(r.joint1_actual_end, r.joint1_start + kRampCounts);
  EXPECT_EQ(r.missed_feedback, 0U);
  EXPECT_EQ(r.late_cycles, 0);
  EXPECT_GT(r.enable_cycles, 2);  // 0x06, 0x07, 0x0F: one cycle each at least
  EXPECT_LT(r.enable_cycles, 10);
}

TEST(ArmScenarioVirtualBus, TheRecordingPassesTheGuestsTraceCheck) {
  const TraceReport t = check_arm_trace(run().trace, TraceLimits{});
  EXPECT_TRUE(t.failures.empty()) << joined(t.failures);
  EXPECT_EQ(t.syncs, static_cast<std::size_t>(run().report.cycles));
  if (const char* dump = std::getenv("SOFTGRASP_CANOPEN_TRACE_DUMP")) {
    std::ofstream out(dump);
    can::write_trace(out, run().trace, "vcan0");
  }
}

TEST(ArmScenarioVirtualBus, TheRecordingPassesAsACandumpLog) {
  // Written in candump's format and parsed back, as canopen_vcan_master --check-trace reads the guest's.
  std::ostringstream text;
  can::write_trace(text, run().trace, "vcan0");
  const auto parsed = can::frames_of(can::parse_trace(text.str(), "virtual.log"));
  ASSERT_EQ(parsed.size(), run().trace.size());
  const TraceReport t = check_arm_trace(parsed, TraceLimits{});
  EXPECT_TRUE(t.failures.empty()) << joined(t.failures);
}

TEST(ArmScenarioVirtualBus, AtTheGuestsPeriodToo) {
  // The guest runs the cycle every 4 ms (docs/vcan.md); the same run here passes the same check.
  constexpr std::int64_t kGuestPeriodNs = 4'000'000;
  const VirtualRun slow(kGuestPeriodNs);
  EXPECT_TRUE(slow.report.failures.empty()) << joined(slow.report.failures);
  TraceLimits limits;
  limits.period_ns = kGuestPeriodNs;
  const TraceReport t = check_arm_trace(slow.trace, limits);
  EXPECT_TRUE(t.failures.empty()) << joined(t.failures);
  EXPECT_NEAR(t.mean_sync_gap_us, 4000.0, 5.0);
  // At 1 ms expected, the same trace fails: the check reads the period.
  EXPECT_FALSE(check_arm_trace(slow.trace, TraceLimits{}).failures.empty());
}

// The check finds what it claims to: each of these edits of a good trace fails it.
template <class Edit>
std::vector<std::string> failures_after(Edit edit) {
  std::vector<can::CanFrame> trace = run().trace;
  edit(trace);
  return check_arm_trace(trace, TraceLimits{}).failures;
}

std::size_t index_of(const std::vector<can::CanFrame>& t, const can::CanFrame& f, std::size_t nth = 0) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (can::same_bytes(t[i], f) && nth-- == 0) return i;
  }
  ADD_FAILURE() << "no " << can::frame_text(f);
  return 0;
}

TEST(ArmScenarioTraceCheck, FindsAMissingBootUp) {
  const auto f = failures_after(
      [](auto& t) { t.erase(t.begin() + static_cast<long>(index_of(t, can::make_frame(0x703, {0}), 1))); });
  ASSERT_FALSE(f.empty());
  EXPECT_NE(f[0].find("node 3"), std::string::npos) << joined(f);
}

TEST(ArmScenarioTraceCheck, FindsAWrongModeOfOperation) {
  const auto f = failures_after([](auto& t) {
    for (auto& frame : t) {
      if (frame.id == 0x602 && frame.data[0] == 0x2F && frame.data[1] == 0x60 && frame.data[2] == 0x60)
        frame.data[4] = 1;
    }
  });
  ASSERT_FALSE(f.empty());
  EXPECT_NE(joined(f).find("node 2: boot SDO requests"), std::string::npos) << joined(f);
}

TEST(ArmScenarioTraceCheck, FindsAMissingSyncAndALateOne) {
  const auto missing = failures_after([](auto& t) {
    const std::size_t sync = index_of(t, can::make_frame(0x080, {}), 300);
    t.erase(t.begin() + static_cast<long>(sync));
  });
  EXPECT_NE(joined(missing).find("largest SYNC gap"), std::string::npos) << joined(missing);
  const auto late = failures_after([](auto& t) {
    const std::size_t sync = index_of(t, can::make_frame(0x080, {}), 300);
    for (std::size_t i = sync; i < t.size(); ++i) t[i].time_ns += 500'000;
  });
  EXPECT_NE(joined(late).find("largest SYNC gap"), std::string::npos) << joined(late);
}

TEST(ArmScenarioTraceCheck, FindsATargetJumpAndAMissingQuickStop) {
  const auto jump = failures_after([](auto& t) {
    std::size_t n = 0;
    for (auto& frame : t) {
      if (frame.id == 0x201 && frame.data[0] == 0x0F && ++n == 200) frame.data[2] ^= 0x40;
    }
  });
  EXPECT_NE(joined(jump).find("node 1: target step"), std::string::npos) << joined(jump);
  const auto no_stop = failures_after([](auto& t) {
    for (auto& frame : t) {
      if (frame.id == 0x204 && frame.data[0] == 0x02) frame.data[0] = 0x0F;
    }
  });
  EXPECT_NE(joined(no_stop).find("node 4: no RPDO1 with the quick stop"), std::string::npos)
      << joined(no_stop);
}

}  // namespace
}  // namespace softgrasp::canopen_vcan
