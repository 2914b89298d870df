#include "softgrasp/rt/clock.hpp"

#include <time.h>

#include <cerrno>

#include "softgrasp/ipc/atomic_word.hpp"

namespace softgrasp::rt {

std::int64_t MonotonicClock::now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {

void sleep_to(std::int64_t deadline_ns) noexcept {
  if (deadline_ns <= 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  // clock_nanosleep returns the error (not -1/errno); EINTR: a signal handler
  // ran (softgraspd blocks its signals, but a debugger may not) — the same
  // absolute deadline is simply slept to again.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

void MonotonicClock::sleep_until(std::int64_t deadline_ns) noexcept {
  if (spin_ns_ == 0) {
    sleep_to(deadline_ns);
    return;
  }
  sleep_to(deadline_ns - spin_ns_);
  while (now_ns() < deadline_ns) ipc::detail::cpu_relax();
}

}  // namespace softgrasp::rt
