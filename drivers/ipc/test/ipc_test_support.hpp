#pragma once
// Helpers shared by the ipc tests: unique segment names that are removed
// afterwards, and an injectable clock.

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "softgrasp/ipc/segment_name.hpp"

namespace softgrasp::ipc::testing {

/// A segment name unique to this process and call ("/softgrasp.t<pid>.<tag><n>"),
/// unlinked again on destruction (also if a test fails half-way).
class ScopedSegmentName {
 public:
  explicit ScopedSegmentName(const std::string& tag) {
    static std::atomic<int> counter{0};
    name_ = segment_name("t" + std::to_string(getpid()), tag + std::to_string(counter.fetch_add(1)));
    unlink_segment(name_);
  }
  ~ScopedSegmentName() { unlink_segment(name_); }
  ScopedSegmentName(const ScopedSegmentName&) = delete;
  ScopedSegmentName& operator=(const ScopedSegmentName&) = delete;

  [[nodiscard]] const std::string& str() const { return name_; }
  operator const std::string&() const { return name_; }  // NOLINT(google-explicit-constructor)

 private:
  std::string name_;
};

/// A clock the test moves by hand: ipc::ClockFn-compatible.
inline std::atomic<std::int64_t> g_fake_now_ns{1'000'000'000};
inline std::int64_t fake_now_ns() noexcept { return g_fake_now_ns.load(std::memory_order_relaxed); }
inline void advance_fake_clock(std::int64_t ns) { g_fake_now_ns.fetch_add(ns, std::memory_order_relaxed); }

}  // namespace softgrasp::ipc::testing
