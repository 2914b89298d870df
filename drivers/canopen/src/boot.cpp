#include "softgrasp/canopen/boot.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include "softgrasp/canopen/nmt.hpp"
#include "softgrasp/canopen/pdo.hpp"
#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {

namespace {

std::string node_text(NodeId node) { return "CANopen node " + std::to_string(node); }

std::string hex32(std::uint32_t value) {
  std::array<char, 16> text{};
  std::snprintf(text.data(), text.size(), "0x%08X", static_cast<unsigned>(value));
  return text.data();
}

std::string_view mode_name(OperationMode mode) {
  switch (mode) {
    case OperationMode::kProfilePosition:
      return "profile position";
    case OperationMode::kProfileVelocity:
      return "profile velocity";
    case OperationMode::kHoming:
      return "homing";
    case OperationMode::kCyclicSynchronousPosition:
      return "cyclic synchronous position";
  }
  return "unknown mode";
}

void send_nmt(can::CanChannel& channel, NmtCommand command, NodeId node, const char* what) {
  const can::IoStatus status = channel.send(make_nmt(command, node));
  if (status != can::IoStatus::kOk) {
    throw core::SystemError(node_text(node) + ": sending NMT " + what + " on " + std::string(channel.name()) +
                            " failed: " + std::string(can::to_string(status)));
  }
}

/// Waits for the node's boot-up frame; other frames are dropped (the cycle is not running yet).
void wait_boot_up(can::CanChannel& channel, const BootSettings& settings, can::ClockFn clock) {
  constexpr std::int64_t kSliceNs = 1'000'000;
  const std::int64_t deadline = clock() + settings.boot_timeout_ns;
  const std::uint32_t id = cob::heartbeat(settings.node);
  can::CanFrame frame;
  for (;;) {
    while (channel.receive(frame) == can::IoStatus::kOk) {
      if (frame.kind == can::FrameKind::kData && !frame.extended && frame.id == id && frame.dlc >= 1 &&
          frame.data[0] == static_cast<std::uint8_t>(NmtState::kBootUp)) {
        return;
      }
    }
    const std::int64_t now = clock();
    if (now >= deadline) {
      std::array<char, 8> id_text{};
      std::snprintf(id_text.data(), id_text.size(), "%03X", static_cast<unsigned>(id));
      throw core::SystemError(node_text(settings.node) + " did not boot: no boot-up frame (0x" +
                              id_text.data() + " [00]) within " +
                              std::to_string(settings.boot_timeout_ns / 1'000'000) +
                              " ms after NMT reset communication on " + std::string(channel.name()));
    }
    const can::IoStatus waited = channel.wait_readable(std::min(deadline, now + kSliceNs));
    if (waited != can::IoStatus::kOk && waited != can::IoStatus::kEmpty) {
      throw core::SystemError(node_text(settings.node) + ": waiting for the boot-up frame on " +
                              std::string(channel.name()) +
                              " failed: " + std::string(can::to_string(waited)));
    }
  }
}

}  // namespace

BootReport boot_node(can::CanChannel& channel, const BootSettings& settings, can::ClockFn clock) {
  const NodeId node = settings.node;
  if (node == 0 || node > kMaxNodeId) {
    throw core::InputError("CANopen boot: node id " + std::to_string(node) + " is not in 1..127");
  }
  send_nmt(channel, NmtCommand::kResetCommunication, node, "reset communication");
  wait_boot_up(channel, settings, clock);

  SdoSession sdo(channel, node, settings.sdo_timeout_ns, clock);
  BootReport report;
  report.device_type = sdo.read_u32(od::kDeviceType, 0);
  const auto profile = static_cast<std::uint16_t>(report.device_type & 0xFFFFU);
  if (profile != kCia402Profile) {
    throw core::InputError(node_text(node) + ": device type 0x1000:00 = " + hex32(report.device_type) +
                           ": device profile " + std::to_string(profile) +
                           ", expected 402 (0x0192, a CiA 402 drive); is the node id in the config right?");
  }
  sdo.write_u16(od::kProducerHeartbeatTime, 0, settings.heartbeat_period_ms);
  configure_arm_pdos(sdo);
  sdo.write_i8(od::kModesOfOperation, 0, static_cast<std::int8_t>(settings.mode));
  const std::int8_t shown = sdo.read_i8(od::kModesOfOperationDisplay, 0);
  if (shown != static_cast<std::int8_t>(settings.mode)) {
    throw core::SystemError(node_text(node) +
                            ": 0x6061:00 modes of operation display = " + std::to_string(shown) +
                            " after writing 0x6060:00 = " + std::to_string(static_cast<int>(settings.mode)) +
                            " (" + std::string(mode_name(settings.mode)) + ")");
  }
  report.mode = static_cast<OperationMode>(shown);
  if (settings.following_error_window > 0) {
    sdo.write_u32(od::kFollowingErrorWindow, 0, settings.following_error_window);
  }
  send_nmt(channel, NmtCommand::kStart, node, "start");
  return report;
}

}  // namespace softgrasp::canopen
