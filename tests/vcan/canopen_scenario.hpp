#pragma once
// The arm's CANopen traffic, run and checked the same way on both CAN
// backends: the SocketCAN channel on the test guest's vcan0 (against
// canopen_sim_responder, candump recording) and the in-process VirtualBus
// (the same simulated drives attached, VirtualBus::record_to recording).
//
// run_arm_scenario: boots the six CSP joints and the profile-position gripper
// with canopen::boot_node, then runs the Master's cycle every period (1 ms):
// enable all; joint 1 follows a ramp of kRampCycles steps of kRampStepCounts;
// hold; quick stop all. It checks from the Master's feedback that the drives
// followed.
//
// check_arm_trace: the recorded bus, frame by frame: each node's boot (NMT
// reset communication, boot-up, the SDO requests of the boot in order with
// non-abort answers, NMT start), the SYNCs and their spacing, one RPDO1 of
// each node between two SYNCs, the enable path's controlwords, joint 1's
// targets ramping (and its TPDO1 position following), the other joints'
// targets still, the quick-stop controlword 0x0002 from one cycle on in
// every node's RPDO1, and the drives' last statuswords out of operation
// enabled.

#include <array>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen_vcan {

inline constexpr std::array<canopen::NodeId, 6> kJoints{1, 2, 3, 4, 5, 6};
inline constexpr canopen::NodeId kGripper = 7;
inline constexpr std::size_t kNodeCount = kJoints.size() + 1;
/// The SYNC period of the arm. [ns]
inline constexpr std::int64_t kArmCyclePeriodNs = 1'000'000;
/// Cycles allowed for every drive to reach operation enabled and follow.
inline constexpr int kEnableCyclesMax = 300;
/// Joint 1's ramp: this many cycles, each moving its target by kRampStepCounts. [counts]
inline constexpr int kRampCycles = 500;
inline constexpr std::int32_t kRampStepCounts = 2;
inline constexpr std::int32_t kRampCounts = kRampCycles * kRampStepCounts;
/// Cycles holding the ramp's end, then cycles after the quick stop request.
inline constexpr int kHoldCycles = 100;
inline constexpr int kStopCycles = 200;
/// The drives' heartbeat (0x1017, written at boot). [ms]
inline constexpr std::uint16_t kHeartbeatMs = 100;

/// Time for the scenario: a clock and a way to wait for frames.
struct ScenarioTiming {
  /// Now [ns]: CLOCK_MONOTONIC, or the virtual bus's clock.
  can::ClockFn clock = &can::monotonic_now_ns;
  /// Returns at `deadline_ns` at the latest, earlier when a frame may be waiting.
  void (*wait)(can::CanChannel& channel, std::int64_t deadline_ns) = nullptr;
  /// The SYNC period (the test guest runs a longer one: docs/vcan.md). [ns]
  std::int64_t period_ns = kArmCyclePeriodNs;
};

struct ScenarioReport {
  std::vector<std::string> failures;
  int cycles = 0;
  int enable_cycles = 0;               ///< cycles until every drive followed
  std::uint64_t missed_feedback = 0;   ///< node-cycles without a fresh TPDO1
  std::int64_t max_cycle_late_ns = 0;  ///< latest a cycle started after its time
  int late_cycles = 0;                 ///< cycles that started over half a period late
  int skipped_cycles = 0;              ///< periods without a cycle (a cycle a whole period late)
  std::int32_t joint1_start = 0;       ///< [counts]
  std::int32_t joint1_actual_end = 0;  ///< after the hold [counts]
  std::int32_t joint1_max_lag = 0;     ///< |target − actual| during the ramp and hold [counts]
  double boot_seconds = 0.0;
  double cycle_seconds = 0.0;
  double cycle_cpu_seconds = 0.0;  ///< this process's CPU time over the cycle
};

/// Boots the nodes and runs the cycle on `channel`; progress lines go to `log` (may be null).
ScenarioReport run_arm_scenario(can::CanChannel& channel, const ScenarioTiming& timing, std::FILE* log);

struct TraceLimits {
  /// The SYNC period the run used. [ns]
  std::int64_t period_ns = kArmCyclePeriodNs;
  /// Largest gap between two SYNCs while the cycle runs; 0: 1.1 periods. [ns]
  std::int64_t max_sync_gap_ns = 0;
  /// The mean SYNC spacing may differ from period_ns by this fraction.
  double mean_sync_tolerance = 0.05;
};

struct TraceReport {
  std::vector<std::string> failures;
  std::size_t frames = 0;
  std::size_t syncs = 0;
  double mean_sync_gap_us = 0.0;
  double p99_sync_gap_us = 0.0;
  double max_sync_gap_us = 0.0;
};

/// Checks a recording of one run_arm_scenario (every frame on the bus, in order).
TraceReport check_arm_trace(std::span<const can::CanFrame> frames, const TraceLimits& limits);

/// The SDO requests boot_node sends `node`, in order, as CiA 301 lays them out.
std::vector<can::CanFrame> expected_boot_sdo_requests(canopen::NodeId node, bool gripper);

}  // namespace softgrasp::canopen_vcan
