#pragma once
// Wakes the DDS publisher thread when the loop has pushed a sample, so a
// sample leaves within microseconds instead of at the next poll.
//
// notify() is wait-free for the loop: one atomic increment, plus one
// FUTEX_WAKE system call only while the publisher is actually asleep
// (no allocation, no lock, never blocks). wait_for() is for the publisher.

#include <atomic>
#include <chrono>
#include <cstdint>

namespace softgrasp::dds {

class Wakeup {
 public:
  Wakeup() = default;
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  /// Any thread; RT-safe.
  void notify() noexcept;
  /// The current sequence; pass it to wait_for() after draining.
  [[nodiscard]] std::uint32_t sequence() const noexcept { return sequence_.load(std::memory_order_acquire); }
  /// Sleeps until the sequence differs from `seen` or the timeout passes.
  void wait_for(std::uint32_t seen, std::chrono::nanoseconds timeout) noexcept;

 private:
  std::atomic<std::uint32_t> sequence_{0};
  std::atomic<std::uint32_t> sleepers_{0};
};

}  // namespace softgrasp::dds
