#pragma once
// softgrasp-arm's exit codes (docs/arm.md; systemd/softgrasp-arm@.service.in
// lists the ones a restart cannot fix in RestartPreventExitStatus=). The
// same numbers as softgraspd's.

namespace softgrasp::arm {

inline constexpr int kExitOk =
    0;  ///< SIGTERM/SIGINT or --duration: drives quick-stopped and disabled; --check-config passed
inline constexpr int kExitRuntimeError =
    1;  ///< a system failure: the bus, a drive that did not boot, an OS call
inline constexpr int kExitBadConfig = 2;       ///< the arm config is invalid; nothing was sent on the bus
inline constexpr int kExitRealtimeFailed = 3;  ///< realtime.policy: enforce and a realtime setting failed
inline constexpr int kExitSetupConflict = 4;  ///< the ArmState channel is taken (another driver for this arm)
inline constexpr int kExitUsage = 64;         ///< bad command line (EX_USAGE)

}  // namespace softgrasp::arm
