// can_socketcan_check: the SocketCAN backend on a real kernel (socketcan_check.hpp).
//
//   can_socketcan_check [--late-tolerance-us N] <interface>   run the check on vcan0 (no other traffic)
//   can_socketcan_check --trace <log>    decode a `candump -L -e vcan0` log recorded during it
//
// Exit status: 0 every check passed; 1 a check failed (each is printed);
// 2 bad input (usage, no such interface, an unreadable log); 3 the system
// refused (e.g. a kernel without AF_CAN).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "check/socketcan_check.hpp"
#include "softgrasp/core/error.hpp"

int main(int argc, char** argv) {
  softgrasp::can::check::CheckOptions options;
  // --late-tolerance-us N: how late wait_readable may return (the test guest's timers fire late).
  if (argc == 4 && std::string(argv[1]) == "--late-tolerance-us") {
    char* end = nullptr;
    const long us = std::strtol(argv[2], &end, 10);
    if (*end != '\0' || us <= 0) argc = 0;
    options.late_tolerance_ns = static_cast<std::int64_t>(us) * 1000;
    argv += 2;
    argc -= 2;
  }
  const bool trace = argc == 3 && std::string(argv[1]) == "--trace";
  if (argc != 2 && !trace) {
    std::fprintf(
        stderr,
        "usage: can_socketcan_check [--late-tolerance-us N] <interface>   (e.g. vcan0, with no other "
        "traffic)\n"
        "       can_socketcan_check --trace <log>   (a candump -L log recorded during the check)\n");
    return 2;
  }
  try {
    if (trace) return softgrasp::can::check::check_candump_log(argv[2], stdout);
    return softgrasp::can::check::run_socketcan_check(argv[1], options, stdout);
  } catch (const softgrasp::core::InputError& e) {
    std::fprintf(stderr, "can_socketcan_check: %s\n", e.what());
    return 2;
  } catch (const softgrasp::core::SystemError& e) {
    std::fprintf(stderr, "can_socketcan_check: %s\n", e.what());
    return 3;
  }
}
