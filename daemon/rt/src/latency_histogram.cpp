#include "softgrasp/rt/latency_histogram.hpp"

#include <bit>
#include <cmath>

namespace softgrasp::rt {

std::uint32_t LatencyHistogram::bucket_of(std::uint64_t value_us) noexcept {
  if (value_us < kLinearBuckets) return static_cast<std::uint32_t>(value_us);
  const auto k = static_cast<std::uint32_t>(std::bit_width(value_us) - 1);  // floor(log2), >= 9
  const std::uint32_t shift = k - 8;                                        // bucket width 2^(k-8)
  const auto sub = static_cast<std::uint32_t>((value_us - (std::uint64_t{1} << k)) >> shift);
  return kLinearBuckets + (k - kLinearBits) * kSubBuckets + sub;
}

std::uint64_t LatencyHistogram::bucket_end_us(std::uint32_t bucket) noexcept {
  if (bucket < kLinearBuckets) return std::uint64_t{bucket} + 1;
  const std::uint32_t k = kLinearBits + (bucket - kLinearBuckets) / kSubBuckets;
  const std::uint32_t sub = (bucket - kLinearBuckets) % kSubBuckets;
  const std::uint64_t width = std::uint64_t{1} << (k - 8);
  return (std::uint64_t{1} << k) + (std::uint64_t{sub} + 1) * width;
}

void LatencyHistogram::record(std::int64_t value_ns) noexcept {
  if (value_ns < 0) value_ns = 0;
  const auto us = static_cast<std::uint64_t>(value_ns / 1000);
  if (us < (std::uint64_t{1} << kMaxBits)) {
    ++counts_[bucket_of(us)];
  } else {
    ++overflow_;
  }
  ++count_;
  if (value_ns > max_ns_) max_ns_ = value_ns;
  sum_ns_ += static_cast<long double>(value_ns);
}

void LatencyHistogram::reset() noexcept {
  counts_.fill(0);
  overflow_ = 0;
  count_ = 0;
  max_ns_ = 0;
  sum_ns_ = 0;
}

double LatencyHistogram::mean_ns() const noexcept {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_ / static_cast<long double>(count_));
}

std::int64_t LatencyHistogram::percentile_ns(double q) const noexcept {
  if (count_ == 0) return 0;
  if (!(q > 0.0)) q = 0.0;
  if (q > 1.0) q = 1.0;
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  if (rank < 1) rank = 1;
  std::uint64_t seen = 0;
  for (std::uint32_t b = 0; b < kBucketCount; ++b) {
    seen += counts_[b];
    if (seen >= rank) {
      const auto end_ns = static_cast<std::int64_t>(bucket_end_us(b) * 1000);
      return end_ns < max_ns_ ? end_ns : max_ns_;
    }
  }
  return max_ns_;  // in the overflow bucket
}

}  // namespace softgrasp::rt
