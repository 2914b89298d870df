#pragma once
// softgraspd's exit codes (docs/daemon.md; systemd/softgraspd.service.in lists
// the ones a restart cannot fix in RestartPreventExitStatus=).

namespace softgrasp::daemon {

inline constexpr int kExitOk = 0;  ///< normal stop (SIGTERM/SIGINT, --duration), or --check-config passed
inline constexpr int kExitRuntimeError = 1;    ///< unexpected failure while running
inline constexpr int kExitBadConfig = 2;       ///< cell config or scene invalid; nothing was started
inline constexpr int kExitRealtimeFailed = 3;  ///< realtime.policy: enforce and a realtime setting failed
/// The cell's resources are taken: another live daemon on the cell (a
/// channel's producer lock), or a file that is not a shm segment (a
/// directory, a symbolic link, a FIFO) under a channel's name. Nothing was
/// started; an operator must clear it, so systemd does not restart.
inline constexpr int kExitSetupConflict = 4;
inline constexpr int kExitUsage = 64;  ///< bad command line (EX_USAGE)

}  // namespace softgrasp::daemon
