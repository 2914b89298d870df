#pragma once
// The check of the SocketCAN backend on a real kernel, as a function so that
// a unit test can run it over an in-process emulation of vcan (fake_vcan.hpp)
// and can_socketcan_check runs it over the real system calls.
//
// run_socketcan_check opens two channels on `interface` (vcan0 in the test
// guest; any CAN interface with no other traffic), the second with
// check_filters(), and checks that:
//  - the frames of check_frames() (standard, extended, remote, 0-8 bytes)
//    sent on one channel arrive on the other with the same bytes and a
//    kernel time stamp within the last second on CLOCK_MONOTONIC, and not on
//    the sender;
//  - the receive filter holds back exactly the frames it should;
//  - wait_readable returns kEmpty at its deadline (within the tolerance) and
//    kOk as soon as a frame arrives;
//  - error frames (vcan carries those a socket writes) set the bus state:
//    bus-off refuses sends, restarted ends it;
//  - the counters agree and nothing was dropped.
// Each failed check is printed as "FAIL <what>: <detail>", each group as
// "ok <group>" or "FAIL <group>".

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "softgrasp/can/socket_api.hpp"

namespace softgrasp::can::check {

struct CheckOptions {
  SocketApi* api = &system_socket_api();
  /// How far from its deadline wait_readable may return [ns].
  std::int64_t deadline_tolerance_ns = 2'000'000;
  /// How late after its deadline it may return; 0: deadline_tolerance_ns. An
  /// emulated machine's timers fire late (the test guest: docs/vcan.md). [ns]
  std::int64_t late_tolerance_ns = 0;
};

/// 0 if every check passed, 1 if one failed. Throws what SocketCanChannel::open throws.
[[nodiscard]] int run_socketcan_check(const std::string& interface, const CheckOptions& options,
                                      std::FILE* out);

/// Decodes a candump -L log recorded while the check ran and compares the
/// check's frames in it with expected_check_trace(): 0 if they agree, else 1.
/// Throws core::InputError for a log that cannot be read or parsed.
[[nodiscard]] int check_candump_log(const std::filesystem::path& log, std::FILE* out);

}  // namespace softgrasp::can::check
