#include "softgrasp/ipc/clock.hpp"

#include <ctime>

namespace softgrasp::ipc {

namespace {
std::int64_t read_clock(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

std::int64_t monotonic_now_ns() noexcept { return read_clock(CLOCK_MONOTONIC); }
std::int64_t realtime_now_ns() noexcept { return read_clock(CLOCK_REALTIME); }

}  // namespace softgrasp::ipc
