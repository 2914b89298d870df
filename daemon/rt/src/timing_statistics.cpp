#include "softgrasp/rt/timing_statistics.hpp"

namespace softgrasp::rt {
namespace {

DistributionSummary summarize(const LatencyHistogram& h) noexcept {
  return {h.percentile_ns(0.50), h.percentile_ns(0.99), h.percentile_ns(0.999), h.max_ns(), h.mean_ns()};
}

constexpr double kNsToS = 1e-9;

}  // namespace

void TimingStatistics::record(std::int64_t lateness_ns, std::int64_t execution_ns, bool overrun,
                              std::uint64_t missed) noexcept {
  lateness_.record(lateness_ns);
  execution_.record(execution_ns);
  if (overrun) {
    ++overruns_;
    missed_ += missed;
    ++consecutive_;
    if (consecutive_ > max_consecutive_) max_consecutive_ = consecutive_;
  } else {
    consecutive_ = 0;
  }
}

void TimingStatistics::reset() noexcept {
  lateness_.reset();
  execution_.reset();
  overruns_ = missed_ = 0;
  consecutive_ = max_consecutive_ = 0;
}

TimingSummary TimingStatistics::summary() const noexcept {
  return {ticks(), overruns_, missed_, max_consecutive_, summarize(lateness_), summarize(execution_)};
}

messages::LoopStatistics TimingStatistics::to_message(double period_s, std::int64_t time_ns) const noexcept {
  messages::LoopStatistics m;
  m.time_ns = time_ns;
  m.period_s = period_s;
  m.steps = ticks();
  m.overruns = overruns_;
  m.exec_p50_s = static_cast<double>(execution_.percentile_ns(0.50)) * kNsToS;
  m.exec_p99_s = static_cast<double>(execution_.percentile_ns(0.99)) * kNsToS;
  m.exec_max_s = static_cast<double>(execution_.max_ns()) * kNsToS;
  m.lateness_p50_s = static_cast<double>(lateness_.percentile_ns(0.50)) * kNsToS;
  m.lateness_p99_s = static_cast<double>(lateness_.percentile_ns(0.99)) * kNsToS;
  m.lateness_max_s = static_cast<double>(lateness_.max_ns()) * kNsToS;
  return m;
}

}  // namespace softgrasp::rt
