#pragma once
// Time sources for channel heartbeats and write stamps.
//
// Producer and reader are on the same host and both use CLOCK_MONOTONIC, so a
// heartbeat written by one process can be aged by another without any clock
// synchronisation. The clock is a plain function pointer (not a virtual
// interface) so it costs one indirect call on the hot path and lets tests
// drive staleness deterministically without sleeping.

#include <cstdint>

namespace softgrasp::ipc {

/// Returns nanoseconds on a clock shared by producer and reader.
using ClockFn = std::int64_t (*)() noexcept;

/// CLOCK_MONOTONIC in ns (vDSO, no syscall, no allocation).
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

/// CLOCK_REALTIME in ns; informational only (the producer's start time in
/// the header, for humans correlating logs). Never used for staleness.
[[nodiscard]] std::int64_t realtime_now_ns() noexcept;

}  // namespace softgrasp::ipc
