#pragma once
// Loop timing statistics, allocation-free (two LatencyHistograms and
// counters; ~70 KB, so a member of a long-lived object, not a local):
//  - wake-up lateness: wake time − deadline (how late the thread got the CPU);
//  - execution time: end of the tick callback − wake time;
//  - overruns: ticks that ended after the next release, and the releases
//    they made the loop skip (see PeriodicSchedule for the policy).

#include <cstdint>

#include "softgrasp/messages/samples.hpp"
#include "softgrasp/rt/latency_histogram.hpp"

namespace softgrasp::rt {

/// Percentiles of one distribution [ns].
struct DistributionSummary {
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t p999_ns = 0;
  std::int64_t max_ns = 0;
  double mean_ns = 0.0;
};

struct TimingSummary {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;        ///< ticks that ended after the next release
  std::uint64_t missed_periods = 0;  ///< releases skipped because of overruns
  std::uint32_t max_consecutive_overruns = 0;
  DistributionSummary lateness;
  DistributionSummary execution;
};

class TimingStatistics {
 public:
  /// One tick: wake-up lateness and execution time [ns]; `overrun` with the
  /// releases it made the loop skip.
  void record(std::int64_t lateness_ns, std::int64_t execution_ns, bool overrun,
              std::uint64_t missed) noexcept;
  void reset() noexcept;

  [[nodiscard]] TimingSummary summary() const noexcept;
  /// The DDS sample (messages::LoopStatistics) for a loop of `period_s`, stamped `time_ns`.
  [[nodiscard]] messages::LoopStatistics to_message(double period_s, std::int64_t time_ns) const noexcept;

  [[nodiscard]] const LatencyHistogram& lateness() const noexcept { return lateness_; }
  [[nodiscard]] const LatencyHistogram& execution() const noexcept { return execution_; }
  [[nodiscard]] std::uint64_t ticks() const noexcept { return lateness_.count(); }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] std::uint64_t missed_periods() const noexcept { return missed_; }

 private:
  LatencyHistogram lateness_;
  LatencyHistogram execution_;
  std::uint64_t overruns_ = 0;
  std::uint64_t missed_ = 0;
  std::uint32_t consecutive_ = 0;
  std::uint32_t max_consecutive_ = 0;
};

}  // namespace softgrasp::rt
