#pragma once
// A wait-free single-writer / single-reader latest-value exchange over three
// preallocated values (a "triple buffer"). The writer fills back(), then
// publish() swaps it with the middle slot; the reader's update() swaps the
// middle slot with its front when something new was published. Neither side
// ever waits for the other, and the value a side is using is never touched
// by the other side: with two buffers the writer would have to wait for the
// reader to let go of the one it is reading (a lock, or a skipped update),
// which is what the third buffer avoids.
//
// Used for the loop ⇄ compliance-updater hand-over: the loop publishes its
// model configuration, the updater publishes complete compliance snapshots.
// T is typically a struct of preallocated Eigen matrices; only indices move.

#include <array>
#include <atomic>
#include <cstdint>

namespace softgrasp::loop {

template <class T>
class TripleBuffer {
 public:
  /// `init` sizes each of the three values (called three times, setup).
  template <class Init>
  explicit TripleBuffer(Init&& init) {
    for (T& v : values_) init(v);
  }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // ---- writer thread
  /// The value the writer may fill (not visible to the reader).
  [[nodiscard]] T& back() noexcept { return values_[back_]; }
  /// Makes back() the newest value; the writer gets a new back().
  void publish() noexcept {
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndexMask;
    published_.fetch_add(1, std::memory_order_relaxed);
  }

  // ---- reader thread
  /// Takes the newest published value into front() if there is one; true if
  /// front() changed.
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndexMask;
    return true;
  }
  /// The reader's current value (stable until its next update()).
  [[nodiscard]] const T& front() const noexcept { return values_[front_]; }
  [[nodiscard]] T& front_mutable() noexcept { return values_[front_]; }

  /// Values published so far (any thread; informational).
  [[nodiscard]] std::uint64_t published() const noexcept {
    return published_.load(std::memory_order_relaxed);
  }

  /// Setup only (no concurrent access): all three values, e.g. to seed them.
  [[nodiscard]] std::array<T, 3>& all_for_setup() noexcept { return values_; }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<T, 3> values_{};
  std::uint8_t back_ = 0;   // writer's
  std::uint8_t front_ = 1;  // reader's
  alignas(64) std::atomic<std::uint8_t> middle_{2};
  alignas(64) std::atomic<std::uint64_t> published_{0};
};

}  // namespace softgrasp::loop
