#include "canopen_scenario.hpp"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <string>

#include "softgrasp/can/trace.hpp"
#include "softgrasp/canopen/boot.hpp"
#include "softgrasp/canopen/cia402_drive.hpp"
#include "softgrasp/canopen/master.hpp"

namespace softgrasp::canopen_vcan {
namespace {

using can::CanFrame;
using canopen::DriveState;

bool is_gripper(canopen::NodeId node) { return node == kGripper; }

std::array<canopen::NodeId, kNodeCount> all_nodes() {
  std::array<canopen::NodeId, kNodeCount> nodes{};
  std::copy(kJoints.begin(), kJoints.end(), nodes.begin());
  nodes[kJoints.size()] = kGripper;
  return nodes;
}

std::int64_t process_cpu_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string node_text(canopen::NodeId node) { return "node " + std::to_string(node); }

std::string hex(unsigned value) {
  std::array<char, 16> text{};
  std::snprintf(text.data(), text.size(), "0x%04X", value);
  return text.data();
}

/// Receives and processes every waiting frame, then waits, until `deadline_ns`.
void serve_until(can::CanChannel& channel, canopen::Master& master, const ScenarioTiming& timing,
                 std::int64_t deadline_ns) {
  CanFrame frame;
  for (;;) {
    while (channel.receive(frame) == can::IoStatus::kOk) master.process(frame);
    if (timing.clock() >= deadline_ns) return;
    timing.wait(channel, deadline_ns);
  }
}

// --- Reading the trace -----------------------------------------------------

constexpr std::uint32_t kNmt = 0x000;
constexpr std::uint32_t kSync = 0x080;

bool is_standard_data(const CanFrame& f, std::uint32_t id) {
  return f.kind == can::FrameKind::kData && !f.extended && f.id == id;
}
std::uint16_t le16(const CanFrame& f, int at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
std::int32_t le32(const CanFrame& f, int at) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[at]) |
                                   (static_cast<std::uint32_t>(f.data[at + 1]) << 8) |
                                   (static_cast<std::uint32_t>(f.data[at + 2]) << 16) |
                                   (static_cast<std::uint32_t>(f.data[at + 3]) << 24));
}

/// The state bits of a statusword (CiA 402 table 31), independently of the library.
bool shows_operation_enabled(std::uint16_t statusword) { return (statusword & 0x6F) == 0x27; }

CanFrame sdo_frame(canopen::NodeId node, std::uint8_t command, std::uint16_t index, std::uint8_t sub,
                   std::uint32_t value) {
  CanFrame f;
  f.id = 0x600U + node;
  f.dlc = 8;
  f.data = {command,
            static_cast<std::uint8_t>(index & 0xFF),
            static_cast<std::uint8_t>(index >> 8),
            sub,
            static_cast<std::uint8_t>(value & 0xFF),
            static_cast<std::uint8_t>((value >> 8) & 0xFF),
            static_cast<std::uint8_t>((value >> 16) & 0xFF),
            static_cast<std::uint8_t>((value >> 24) & 0xFF)};
  return f;
}

class TraceChecker {
 public:
  TraceChecker(std::span<const CanFrame> frames, const TraceLimits& limits, TraceReport& report)
      : frames_(frames), limits_(limits), report_(report) {}

  void run() {
    report_.frames = frames_.size();
    std::size_t at = 0;
    for (const canopen::NodeId node : all_nodes()) {
      if (!check_boot(node, at)) return;
    }
    const std::size_t cycle_start = at;
    check_syncs(cycle_start);
    for (const canopen::NodeId node : all_nodes()) check_rpdos(node, cycle_start);
    check_joint1_ramp(cycle_start);
    check_quick_stop(cycle_start);
  }

 private:
  void fail(const std::string& what) { report_.failures.push_back(what); }

  /// The index of the first frame at or after `from` that `match` accepts, or frames_.size().
  template <class Match>
  std::size_t find(std::size_t from, Match match) const {
    for (std::size_t i = from; i < frames_.size(); ++i) {
      if (match(frames_[i])) return i;
    }
    return frames_.size();
  }

  /// NMT reset communication, boot-up, the boot's SDOs in order (each answered, no abort), NMT start.
  /// `at`: where to start looking; on success, just past the NMT start.
  bool check_boot(canopen::NodeId node, std::size_t& at) {
    const std::string who = node_text(node);
    const CanFrame reset = can::make_frame(kNmt, {0x82, node});
    const std::size_t r = find(at, [&](const CanFrame& f) { return can::same_bytes(f, reset); });
    if (r == frames_.size()) {
      fail(who + ": no NMT reset communication " + can::frame_text(reset));
      return false;
    }
    const CanFrame boot_up = can::make_frame(0x700U + node, {0x00});
    const std::size_t b = find(r + 1, [&](const CanFrame& f) { return can::same_bytes(f, boot_up); });
    if (b == frames_.size()) {
      fail(who + ": no boot-up " + can::frame_text(boot_up) + " after the NMT reset");
      return false;
    }
    const CanFrame start = can::make_frame(kNmt, {0x01, node});
    const std::size_t s = find(b + 1, [&](const CanFrame& f) { return can::same_bytes(f, start); });
    if (s == frames_.size()) {
      fail(who + ": no NMT start " + can::frame_text(start) + " after its boot-up");
      return false;
    }
    // Between the boot-up and the start: the SDO requests exactly, each answered without an abort.
    std::vector<CanFrame> requests;
    std::size_t responses = 0;
    for (std::size_t i = b + 1; i < s; ++i) {
      const CanFrame& f = frames_[i];
      if (is_standard_data(f, 0x600U + node)) requests.push_back(f);
      if (is_standard_data(f, 0x580U + node)) {
        ++responses;
        if (f.data[0] == 0x80) fail(who + ": SDO abort during the boot: " + can::frame_text(f));
      }
      if (is_standard_data(f, kNmt) || is_standard_data(f, kSync)) {
        fail(who + ": " + can::frame_text(f) + " during its boot");
      }
    }
    const std::string difference =
        can::trace_difference(expected_boot_sdo_requests(node, is_gripper(node)), requests);
    if (!difference.empty()) fail(who + ": boot SDO requests: " + difference);
    if (responses != requests.size()) {
      fail(who + ": " + std::to_string(requests.size()) + " SDO requests, " + std::to_string(responses) +
           " responses");
    }
    at = s + 1;
    return true;
  }

  void check_syncs(std::size_t from) {
    std::vector<std::int64_t> gaps;
    std::int64_t last = -1;
    for (std::size_t i = from; i < frames_.size(); ++i) {
      const CanFrame& f = frames_[i];
      if (!is_standard_data(f, kSync)) continue;
      if (f.dlc != 0) fail("SYNC with data: " + can::frame_text(f));
      ++report_.syncs;
      syncs_.push_back(i);
      if (last >= 0) gaps.push_back(f.time_ns - last);
      last = f.time_ns;
    }
    const std::size_t expected_min = kRampCycles + kHoldCycles + kStopCycles;
    if (report_.syncs < expected_min) {
      fail(std::to_string(report_.syncs) + " SYNCs, expected at least " + std::to_string(expected_min));
    }
    if (gaps.empty()) return;
    std::int64_t sum = 0;
    for (const std::int64_t g : gaps) sum += g;
    std::vector<std::int64_t> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    report_.mean_sync_gap_us = static_cast<double>(sum) / static_cast<double>(gaps.size()) / 1e3;
    report_.p99_sync_gap_us = static_cast<double>(sorted[sorted.size() * 99 / 100]) / 1e3;
    report_.max_sync_gap_us = static_cast<double>(sorted.back()) / 1e3;
    const double period_us = static_cast<double>(limits_.period_ns) / 1e3;
    if (std::abs(report_.mean_sync_gap_us - period_us) > limits_.mean_sync_tolerance * period_us) {
      fail("mean SYNC spacing " + std::to_string(report_.mean_sync_gap_us) + " us, expected " +
           std::to_string(period_us) + " us");
    }
    const std::int64_t max_gap =
        limits_.max_sync_gap_ns > 0 ? limits_.max_sync_gap_ns : limits_.period_ns * 11 / 10;
    if (sorted.back() > max_gap) {
      fail("largest SYNC gap " + std::to_string(report_.max_sync_gap_us) + " us, limit " +
           std::to_string(max_gap / 1000) + " us");
    }
    if (sorted.front() <= 0) fail("two SYNCs with no time between them");
  }

  /// Node `node`'s RPDO1 frames of the cycle: one before each SYNC; their controlwords.
  void check_rpdos(canopen::NodeId node, std::size_t from) {
    const std::string who = node_text(node);
    const std::uint32_t id = 0x200U + node;
    std::size_t rpdo = from;
    std::vector<std::uint16_t> controlwords;
    for (const std::size_t sync : syncs_) {
      std::size_t count = 0;
      for (std::size_t i = rpdo; i < sync; ++i) {
        if (!is_standard_data(frames_[i], id)) continue;
        ++count;
        if (frames_[i].dlc != 6) fail(who + ": RPDO1 of " + std::to_string(frames_[i].dlc) + " bytes");
        controlwords.push_back(le16(frames_[i], 0));
      }
      if (count != 1) {
        fail(who + ": " + std::to_string(count) + " RPDO1 frames before SYNC " + std::to_string(sync) +
             ", expected 1");
        return;
      }
      rpdo = sync + 1;
    }
    // The enable path: 0x06, 0x07, 0x0F in this order (bits 0-3 and 7; the gripper's bits 4-6 aside).
    std::size_t step = 0;
    constexpr std::array<std::uint16_t, 3> kPath{0x0006, 0x0007, 0x000F};
    for (const std::uint16_t cw : controlwords) {
      if (step < kPath.size() && (cw & 0x8F) == kPath[step]) ++step;
    }
    if (step != kPath.size()) fail(who + ": RPDO1 controlwords never went 0x0006, 0x0007, 0x000F");
    rpdo_controlwords_[node] = std::move(controlwords);
  }

  /// Joint 1's targets ramp by kRampStepCounts per cycle over kRampCounts; the others' stay; TPDO1 follows.
  void check_joint1_ramp(std::size_t from) {
    for (const canopen::NodeId node : kJoints) {
      std::vector<std::int32_t> targets;
      for (std::size_t i = from; i < frames_.size(); ++i) {
        const CanFrame& f = frames_[i];
        if (is_standard_data(f, 0x200U + node) && f.dlc == 6 && le16(f, 0) == 0x000F) {
          targets.push_back(le32(f, 2));
        }
      }
      if (targets.empty()) {
        fail(node_text(node) + ": no RPDO1 with controlword 0x000F");
        continue;
      }
      const auto [low, high] = std::minmax_element(targets.begin(), targets.end());
      if (node != kJoints[0]) {
        if (*high - *low > 0) {
          fail(node_text(node) + ": target moved from " + std::to_string(*low) + " to " +
               std::to_string(*high));
        }
        continue;
      }
      for (std::size_t k = 1; k < targets.size(); ++k) {
        const std::int32_t step = targets[k] - targets[k - 1];
        if (step < 0 || step > kRampStepCounts) {
          fail("node 1: target step " + std::to_string(step) + " in RPDO1 " + std::to_string(k));
          return;
        }
      }
      if (targets.back() - targets.front() != kRampCounts) {
        fail("node 1: targets went from " + std::to_string(targets.front()) + " to " +
             std::to_string(targets.back()) + ", expected a ramp of " + std::to_string(kRampCounts));
      }
      // The drive followed, as its TPDO1 says.
      std::int32_t last_position = 0;
      bool seen = false;
      for (std::size_t i = from; i < frames_.size(); ++i) {
        const CanFrame& f = frames_[i];
        if (is_standard_data(f, 0x181) && f.dlc >= 6) {
          last_position = le32(f, 2);
          seen = true;
        }
      }
      if (!seen) {
        fail("node 1: no TPDO1 (0x181)");
      } else if (std::abs(last_position - targets.back()) > 20) {
        fail("node 1: last TPDO1 position " + std::to_string(last_position) + ", the ramp ended at " +
             std::to_string(targets.back()));
      }
    }
  }

  /// From one cycle on, every node's RPDO1 carries quick stop 0x0002, and the drives leave operation enabled.
  void check_quick_stop(std::size_t from) {
    std::size_t first_stop_cycle = 0;
    bool first = true;
    for (const canopen::NodeId node : all_nodes()) {
      const std::vector<std::uint16_t>& cws = rpdo_controlwords_[node];
      const auto stop =
          std::find_if(cws.begin(), cws.end(), [](std::uint16_t cw) { return (cw & 0x8F) == 0x0002; });
      if (stop == cws.end()) {
        fail(node_text(node) + ": no RPDO1 with the quick stop controlword 0x0002");
        continue;
      }
      const auto cycle = static_cast<std::size_t>(stop - cws.begin());
      if (std::any_of(stop, cws.end(), [](std::uint16_t cw) { return (cw & 0x8F) != 0x0002; })) {
        fail(node_text(node) + ": a controlword other than 0x0002 after the quick stop");
      }
      if (cws.size() - cycle < static_cast<std::size_t>(kStopCycles)) {
        fail(node_text(node) + ": quick stop in the last " + std::to_string(cws.size() - cycle) +
             " cycles only");
      }
      if (first) {
        first_stop_cycle = cycle;
        first = false;
      } else if (cycle != first_stop_cycle) {
        fail(node_text(node) + ": quick stop from cycle " + std::to_string(cycle) + ", node 1's from " +
             std::to_string(first_stop_cycle));
      }
      std::uint16_t statusword = 0;
      for (std::size_t i = from; i < frames_.size(); ++i) {
        if (is_standard_data(frames_[i], 0x180U + node) && frames_[i].dlc >= 2)
          statusword = le16(frames_[i], 0);
      }
      if (shows_operation_enabled(statusword)) {
        fail(node_text(node) + ": last TPDO1 statusword " + hex(statusword) +
             " after the quick stop: operation enabled");
      }
    }
  }

  std::span<const CanFrame> frames_;
  const TraceLimits& limits_;
  TraceReport& report_;
  std::vector<std::size_t> syncs_;
  std::array<std::vector<std::uint16_t>, canopen::kMaxNodeId + 1> rpdo_controlwords_{};
};

}  // namespace

std::vector<CanFrame> expected_boot_sdo_requests(canopen::NodeId node, bool gripper) {
  constexpr std::uint8_t kUpload = 0x40;
  constexpr std::uint8_t kDownload1 = 0x2F;
  constexpr std::uint8_t kDownload2 = 0x2B;
  constexpr std::uint8_t kDownload4 = 0x23;
  std::vector<CanFrame> r;
  r.push_back(sdo_frame(node, kUpload, 0x1000, 0, 0));
  r.push_back(sdo_frame(node, kDownload2, 0x1017, 0, kHeartbeatMs));
  // CiA 301's mapping procedure: invalidate, count 0, entries, count, transmission type 1, valid.
  auto pdo = [&](std::uint16_t communication, std::uint16_t mapping, std::uint32_t cob_id,
                 std::initializer_list<std::uint32_t> entries) {
    r.push_back(sdo_frame(node, kDownload4, communication, 1, cob_id | 0x80000000U));
    r.push_back(sdo_frame(node, kDownload1, mapping, 0, 0));
    std::uint8_t sub = 1;
    for (const std::uint32_t e : entries) r.push_back(sdo_frame(node, kDownload4, mapping, sub++, e));
    r.push_back(sdo_frame(node, kDownload1, mapping, 0, static_cast<std::uint32_t>(entries.size())));
    r.push_back(sdo_frame(node, kDownload1, communication, 2, 1));
    r.push_back(sdo_frame(node, kDownload4, communication, 1, cob_id));
  };
  pdo(0x1400, 0x1600, 0x200U + node, {0x60400010, 0x607A0020});  // RPDO1: controlword, target position
  pdo(0x1800, 0x1A00, 0x180U + node, {0x60410010, 0x60640020});  // TPDO1: statusword, position actual
  pdo(0x1801, 0x1A01, 0x280U + node, {0x606C0020});              // TPDO2: velocity actual
  r.push_back(sdo_frame(node, kDownload1, 0x6060, 0, gripper ? 1 : 8));  // profile position / CSP
  r.push_back(sdo_frame(node, kUpload, 0x6061, 0, 0));
  return r;
}

TraceReport check_arm_trace(std::span<const CanFrame> frames, const TraceLimits& limits) {
  TraceReport report;
  TraceChecker(frames, limits, report).run();
  return report;
}

ScenarioReport run_arm_scenario(can::CanChannel& channel, const ScenarioTiming& timing, std::FILE* log) {
  ScenarioReport report;
  auto fail = [&report](std::string what) { report.failures.push_back(std::move(what)); };

  const std::int64_t boot_start = timing.clock();
  for (const canopen::NodeId node : all_nodes()) {
    canopen::BootSettings settings;
    settings.node = node;
    settings.mode = is_gripper(node) ? canopen::OperationMode::kProfilePosition
                                     : canopen::OperationMode::kCyclicSynchronousPosition;
    settings.heartbeat_period_ms = kHeartbeatMs;
    settings.sdo_timeout_ns = 500'000'000;  // a TCG guest answers in well under this
    (void)canopen::boot_node(channel, settings, timing.clock);
  }
  const std::int64_t cycle_start = timing.clock();
  const std::int64_t cpu_start = process_cpu_ns();
  report.boot_seconds = static_cast<double>(cycle_start - boot_start) * 1e-9;
  if (log != nullptr) std::fprintf(log, "booted %zu nodes in %.3f s\n", kNodeCount, report.boot_seconds);

  std::array<canopen::NodeConfig, kNodeCount> configs{};
  const auto nodes = all_nodes();
  for (std::size_t i = 0; i < kNodeCount; ++i) {
    configs[i].node = nodes[i];
    configs[i].mode = is_gripper(nodes[i]) ? canopen::OperationMode::kProfilePosition
                                           : canopen::OperationMode::kCyclicSynchronousPosition;
    configs[i].heartbeat_period_ns = std::int64_t{kHeartbeatMs} * 1'000'000;
  }
  canopen::Master master(configs, cycle_start);
  master.request_all(canopen::DriveRequest::kEnable);

  std::array<std::int32_t, kJoints.size()> targets{};
  enum class Phase { kEnable, kRamp, kHold, kStop, kDone };
  Phase phase = Phase::kEnable;
  int in_phase = 0;
  const std::int64_t period = timing.period_ns;
  std::int64_t next = cycle_start + period;
  while (phase != Phase::kDone) {
    serve_until(channel, master, timing, next);
    const std::int64_t now = timing.clock();
    report.max_cycle_late_ns = std::max(report.max_cycle_late_ns, now - next);
    if (now - next > period / 2) ++report.late_cycles;

    for (std::size_t i = 0; i < kNodeCount; ++i) {
      const canopen::NodeEvents events = master.take_events(i);
      constexpr std::uint8_t kBad =
          canopen::node_event::kHeartbeatLost | canopen::node_event::kReset | canopen::node_event::kEmcy;
      if ((events.node & kBad) != 0) {
        fail(node_text(nodes[i]) + ": node events " + hex(events.node) +
             " (1 heartbeat lost, 4 reset, 8 EMCY) in cycle " + std::to_string(report.cycles));
      }
      if (report.cycles > 1 && master.status(i).missed_cycles > 0) ++report.missed_feedback;
    }
    switch (phase) {
      case Phase::kEnable:
        if (master.all_following()) {
          report.enable_cycles = in_phase;
          for (std::size_t j = 0; j < kJoints.size(); ++j)
            targets[j] = master.status(j).feedback.position_actual;
          report.joint1_start = targets[0];
          phase = Phase::kRamp;
          in_phase = 0;
        } else if (in_phase >= kEnableCyclesMax) {
          fail("the drives did not all follow within " + std::to_string(kEnableCyclesMax) + " cycles");
          phase = Phase::kStop;
          in_phase = 0;
          master.request_all(canopen::DriveRequest::kQuickStop);
        } else {
          ++in_phase;
          for (std::size_t j = 0; j < kJoints.size(); ++j)
            targets[j] = master.status(j).feedback.position_actual;
        }
        break;
      case Phase::kRamp:
        targets[0] += kRampStepCounts;
        if (++in_phase == kRampCycles) {
          phase = Phase::kHold;
          in_phase = 0;
        }
        break;
      case Phase::kHold:
        if (++in_phase == kHoldCycles) {
          report.joint1_actual_end = master.status(0).feedback.position_actual;
          phase = Phase::kStop;
          in_phase = 0;
          master.request_all(canopen::DriveRequest::kQuickStop);
        }
        break;
      case Phase::kStop:
        if (++in_phase > kStopCycles) phase = Phase::kDone;
        break;
      case Phase::kDone:
        break;
    }
    if (phase == Phase::kRamp || phase == Phase::kHold) {
      const std::int32_t lag =
          std::abs(master.status(0).target_position - master.status(0).feedback.position_actual);
      report.joint1_max_lag = std::max(report.joint1_max_lag, lag);
    }
    if (phase == Phase::kDone) break;
    for (const CanFrame& f : master.write_cycle(targets, timing.clock())) {
      const can::IoStatus s = channel.send(f);
      if (s != can::IoStatus::kOk) {
        fail("send " + can::frame_text(f) + ": " + std::string(can::to_string(s)));
      }
    }
    ++report.cycles;
    // A cycle that starts a whole period late is skipped, not caught up with
    // a burst of SYNCs (as a real-time loop does: a SYNC's spacing is what
    // the drives' velocity estimate reads).
    next += period;
    const std::int64_t after = timing.clock();
    if (after >= next + period) {
      report.skipped_cycles += static_cast<int>((after - next) / period);
      next += (after - next) / period * period;
    }
  }
  // The last cycle's TPDOs.
  serve_until(channel, master, timing, next + 5 * period);
  report.cycle_seconds = static_cast<double>(timing.clock() - cycle_start) * 1e-9;
  report.cycle_cpu_seconds = static_cast<double>(process_cpu_ns() - cpu_start) * 1e-9;

  // What the feedback says.
  const std::int32_t end_target = report.joint1_start + kRampCounts;
  if (std::abs(report.joint1_actual_end - end_target) > 20) {
    fail("joint 1 at " + std::to_string(report.joint1_actual_end) + " counts after the hold, target " +
         std::to_string(end_target));
  }
  if (report.joint1_max_lag > 200) {
    fail("joint 1 lagged its target by up to " + std::to_string(report.joint1_max_lag) + " counts");
  }
  for (std::size_t i = 0; i < kNodeCount; ++i) {
    const DriveState state = canopen::decode_statusword(master.status(i).feedback.statusword);
    if (state != DriveState::kQuickStopActive && state != DriveState::kSwitchOnDisabled) {
      fail(node_text(nodes[i]) + ": in " + std::string(canopen::to_string(state)) + " after the quick stop");
    }
    if (master.drive(i).faulted()) {
      fail(node_text(nodes[i]) + ": faulted: " + std::string(master.drive(i).fault_reason()));
    }
    if (i > 0 && i < kJoints.size() && master.status(i).feedback.position_actual != targets[i]) {
      fail(node_text(nodes[i]) + ": moved to " + std::to_string(master.status(i).feedback.position_actual));
    }
  }
  return report;
}

}  // namespace softgrasp::canopen_vcan
