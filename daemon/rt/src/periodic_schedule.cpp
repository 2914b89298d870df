#include "softgrasp/rt/periodic_schedule.hpp"

namespace softgrasp::rt {

ScheduleAdvance PeriodicSchedule::advance(std::int64_t end_ns) noexcept {
  const std::uint64_t next = index_ + 1;
  const std::int64_t next_release = start_ns_ + static_cast<std::int64_t>(next) * period_ns_;
  if (end_ns <= next_release) {
    index_ = next;
    return {};
  }
  // First j with start + j·period >= end: j = ceil((end − start) / period).
  const std::int64_t since_start = end_ns - start_ns_;
  const auto j = static_cast<std::uint64_t>((since_start + period_ns_ - 1) / period_ns_);
  const std::uint64_t missed = j - next;  // releases next .. j−1 are skipped
  index_ = j;
  return {true, missed};
}

}  // namespace softgrasp::rt
